"""Record selection benchmark: select and scale 11 of the 44 far-field records to an ASCE 7
MCE_R target on 100 periods (``rockflex.studies.scaling.scale_suite``), beside its floor —
the 44 records' exact SDOF spectra on the same grid alone (``pseudo_acceleration``) — in
one process, medians over repeats. Not a test: prints a table.

    python benchmarks/scaling.py [--repeats 5]
"""
from __future__ import annotations

import argparse

from baseline import median_time  # benchmarks/baseline.py, beside this script

from rockflex.io.records import suite_records
from rockflex.model.sdof import pseudo_acceleration
from rockflex.studies.hazard import target_spectrum
from rockflex.studies.scaling import period_grid, scale_suite

TARGET = {"kind": "asce7", "SDS": 1.0, "SD1": 0.6, "TL": 8.0, "level": "MCE_R"}
T1 = 1.2




def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    records = suite_records("far-field")
    target = target_spectrum(TARGET)
    periods = period_grid((0.2 * T1, 2.0 * T1))
    t_select = median_time(lambda: scale_suite(target, {"select": 11}, T1), args.repeats)
    t_floor = median_time(lambda: [pseudo_acceleration(r, periods) for r in records], args.repeats)
    print(f"{'select 11 of 44, 100 periods':34s} {t_select:10.4g} s")
    print(f"{'the 44 spectra alone (floor)':34s} {t_floor:10.4g} s")
    print(f"{'ratio selection / floor':34s} {t_select / t_floor:10.3g}")


if __name__ == "__main__":
    main()
