"""Export of a rocking system to an OpenSeesPy script, the peer rockflex is compared with
(see ``docs/opensees.md``). The script itself is ``opensees/script.py``."""
from .export import (
    CONTACT_DAMPING,
    CONTACT_RATIO,
    DAMPING,
    GRAVITY,
    PODIUM_CONTACT_DAMPING,
    export_opensees,
    model_script,
    opensees_model,
    run_model,
    write_record,
)

__all__ = ["export_opensees", "model_script", "opensees_model", "write_record", "run_model",
           "GRAVITY", "DAMPING", "CONTACT_RATIO", "CONTACT_DAMPING", "PODIUM_CONTACT_DAMPING"]
