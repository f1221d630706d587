"""The ``rockflex`` command line: a thin shell over the Python API.

Exit status 0 on success; 2 on bad input, with one line ``error: <field>: <what is
wrong>`` on stderr and no traceback; 1 on an internal fault.
"""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer

try:                                   # typer ≥ 0.22 carries its own copy of click
    from typer._click import exceptions as _click_exc
except ImportError:                    # pragma: no cover - older typer uses click itself
    from click import exceptions as _click_exc

from .errors import InputError

try:                                   # typer ≥ 0.2x converts every parameter by pydantic
    from typer._coercion import RuntimeParam as _RuntimeParam
    from typer._param_types import coerce_cli_path as _coerce_cli_path
except ImportError:                    # pragma: no cover - older typer converts by click types
    _RuntimeParam = None
from typer.core import TyperCommand, TyperGroup

_PLAIN_TYPES = (str, int, float, bool, Path)
_NOT_A = {int: "Input should be a valid integer, unable to parse string as an integer",
          float: "Input should be a valid number, unable to parse string as a number",
          bool: "Input should be a valid boolean, unable to interpret input"}
_BOOLS = {"0": False, "off": False, "f": False, "false": False, "n": False, "no": False, "": False,
          "1": True, "on": True, "t": True, "true": True, "y": True, "yes": True}


def _plain_value(value, annotation):
    """A command-line string (or a parameter's default) as ``annotation`` — one of
    :data:`_PLAIN_TYPES` — as typer's pydantic conversion takes it (surrounding blanks,
    ``1_000``, ``nan``, ``inf``; an int written ``2.0``; yes/no). ValueError if it is not one."""
    if annotation is str:
        return value if isinstance(value, str) else str(value)
    if annotation is Path:
        return value if isinstance(value, Path) else Path(value)
    if annotation is bool:
        return value if isinstance(value, bool) else _BOOLS[str(value).strip().lower()]
    if isinstance(value, bool):
        raise ValueError(value)
    if isinstance(value, (int, float)) and (annotation is float or isinstance(value, int)):
        return annotation(value)
    text = str(value).strip()
    if not text.isascii():
        raise ValueError(value)
    if annotation is int and "." in text and text.partition(".")[2].strip("0") == "":
        text = text.partition(".")[0]
    return annotation(text)


if _RuntimeParam is not None:
    class _PlainParam(_RuntimeParam):
        """A parameter of :data:`_PLAIN_TYPES` converted without pydantic."""

        def _coerce_value(self, value, param, ctx):
            try:
                value = _plain_value(value, self.annotation)
            except (KeyError, TypeError, ValueError):
                raise _click_exc.BadParameter(_NOT_A[self.annotation], ctx=ctx, param=param) from None
            if self.annotation is Path:              # typer's own checks of a path
                return _coerce_cli_path(value, self.parameter_info, path_type=Path, param=param, ctx=ctx)
            return value


def _convert_plainly(params) -> None:
    """Give the str, int, float, bool and path parameters among ``params`` the conversion of
    :func:`_plain_value` instead of typer's: typer ≥ 0.2x builds a pydantic TypeAdapter for
    every parameter of the command it runs, and importing pydantic is a tenth of a second
    of each command line. Parameters with a parser, a click type or bounds keep typer's."""
    if _RuntimeParam is None:
        return
    for param in params:
        desc = getattr(param, "type_descriptor", None)
        info = getattr(desc, "parameter_info", None)
        if (info is None or desc.annotation not in _PLAIN_TYPES or info.parser is not None
                or getattr(info, "click_type", None) is not None or info.min is not None
                or info.max is not None or getattr(param, "_runtime_param", False) is not None):
            continue
        param._runtime_param = _PlainParam(parameter_info=info, annotation=desc.annotation)


class _PlainParameters:
    """Mixed into a typer command or group: its plain parameters converted without
    pydantic (:func:`_convert_plainly`) before it parses its arguments."""

    def parse_args(self, ctx, args):
        _convert_plainly(self.get_params(ctx))
        return super().parse_args(ctx, args)


class PlainCommand(_PlainParameters, TyperCommand):
    """A rockflex command."""


class PlainGroup(_PlainParameters, TyperGroup):
    """The ``rockflex`` group (its options: ``--version``, completion)."""


app = typer.Typer(cls=PlainGroup, add_completion=True, no_args_is_help=True, pretty_exceptions_enable=False,
                  rich_markup_mode=None,
                  help="Seismic analysis of buildings on rocking foundations and rocking podiums.")

QUIET_HELP = "no progress bar and nothing printed but errors (and --json)"


def _print_version(value: bool):
    if value:
        from .version import __version__
        print(f"rockflex {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_print_version, is_eager=True,
                                       help="print rockflex's version and exit")):
    """Seismic analysis of buildings on rocking foundations and rocking podiums."""


def _console():
    from rich.console import Console
    return Console()


def _system(spec: str):
    from .io.systems import PRESETS, load_system
    if spec not in PRESETS and not Path(spec).exists():
        raise InputError("system", f"no such file or preset: {spec} (presets: {', '.join(PRESETS)})")
    return load_system(spec)


@app.command(cls=PlainCommand)
def modes(system: str = typer.Argument(..., help="system file (.json/.toml) or preset name"),
          json_: bool = typer.Option(False, "--json", help="print JSON instead of a table"),
          gravity: Optional[str] = typer.Option(None, "--gravity",
                                                help="none or p-delta (default: the system file's)")):
    """Fixed-base and uplifted vibration properties of a rocking system."""
    from .io.output import dumps, modes_summary
    from .model.gravity import with_gravity
    from .model.uplifted import uplifted_modes

    s = _system(system)
    if gravity is not None:
        s = with_gravity(s, gravity)
    up = uplifted_modes(s)
    doc = modes_summary(s, up)
    if json_:
        print(dumps(doc))
        return
    from rich.table import Table
    md = s.building.modes
    table = Table(title=f"{s.building.kind} building, {s.building.stories} stories, on a {s.kind}"
                  + ("" if s.gravity == "none" else f", gravity {s.gravity}"))
    from rich.markup import escape
    for col in ("mode", "ω [rad/s]", "T [s]", "ω* [rad/s]", "T* [s]", "ω*/ω"):
        table.add_column(escape(col), justify="right")
    for n in range(s.building.stories):
        table.add_row(str(n + 1), f"{md.frequencies[n]:.4f}", f"{md.periods[n]:.4f}",
                      f"{up.frequencies[n]:.4f}", f"{2 * 3.141592653589793 / up.frequencies[n]:.4f}",
                      f"{up.ratios[n]:.4f}")
    con = _console()
    con.print(table)
    r = doc["rocking"]
    con.print(f"p² = {r['p2']:.6g} s⁻²   θ_ov = {r['overturning_angle']:.6g} rad   "
              f"M_r = {r['resisting_moment']:.6g} N·m   "
              f"rocking eigenvalue = {r['rocking_eigenvalue']:.6g} s⁻²")
    if s.kind == "podium":
        con.print(f"r = {r['restitution']:.6g}   α = {r['alpha']:.6g} rad   H/B = {s.aspect_ratio:.6g}")
    else:
        con.print(f"h*₁/B = {s.aspect_ratio:.6g}   m_t g B / I_θ = {s.resisting_moment / s.inertia:.6g} s⁻²")
    con.print(f"secular equation vs eigenproblem: largest relative difference "
              f"{up.max_relative_difference:.2e}")


@app.command(cls=PlainCommand)
def simulate(system: str = typer.Argument(..., help="system file (.json/.toml) or preset name"),
             record: str = typer.Option(..., "--record",
                                        help="record file (.AT2, text) or name (see `rockflex records`)"),
             scale: float = typer.Option(1.0, "--scale", help="factor on the record"),
             units: str = typer.Option("g", "--units", help="record units: g or m/s2"),
             dt: Optional[float] = typer.Option(None, "--dt", help="time step of a one-column record [s]"),
             model: str = typer.Option("surrogate", "--model",
                                       help="full, surrogate or surrogate-ma (the surrogate with the "
                                            "truncated modes' quasi-static part in u and V_b)"),
             modes_: Optional[int] = typer.Option(None, "--modes",
                                                  help="modes kept by the surrogate (default 1)"),
             json_: bool = typer.Option(False, "--json", help="print JSON"),
             overturning: str = typer.Option("free-motion", "--overturning",
                                             help="free-motion (decided after the record) or threshold "
                                                  "(stop at the first |θ| = θ_ov)"),
             out: Optional[Path] = typer.Option(None, "--out", help="time series file: .csv, .npz or .nc"),
             plot: Optional[Path] = typer.Option(None, "--plot", help="figure: .png, .pdf or .svg"),
             gravity: Optional[str] = typer.Option(None, "--gravity",
                                                   help="none or p-delta (default: the system file's)")):
    """Time-history response of a rocking system to a ground motion."""
    from .io import records as rec
    from .io.output import check_plot_path, check_series_path, dumps, write_series
    from .plotting.response import plot_response
    from .simulate import simulate as run

    s = _system(system)
    if out is not None:
        check_series_path(out)
    if plot is not None:
        check_plot_path(plot)
    if scale < 0 or scale != scale:
        raise InputError("scale", f"must be a non-negative number, got {scale}")
    ground = rec.load(record, units=units, dt=dt)
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        resp = run(s, ground, model=model, modes=modes_, scale=scale,
                   series=out is not None or plot is not None, gravity=gravity,
                   overturning=overturning)
    if out is not None:
        write_series(resp, out)
    if plot is not None:
        plot_response(resp, plot)
    doc = resp.summary()
    doc["record"] = ground.name
    doc["scale"] = scale
    if json_:
        print(dumps(doc))
        return
    con = _console()
    con.print(f"{resp.model} model, {resp.modes} mode(s), record {ground.name} × {scale:g}"
              + ("" if resp.hybrid.system.gravity == "none" else f", gravity {resp.hybrid.system.gravity}"))
    con.print(f"θ_max = {resp.theta_max:.6g} rad (θ_ov = {resp.hybrid.overturning_angle:.6g})   "
              f"roof displacement max = {resp.roof_displacement_max:.6g} m   "
              f"base shear max = {resp.base_shear_max:.6g} N")
    con.print(f"uplifts {resp.uplifts}, impacts {resp.impacts}, "
              + (f"OVERTURNED at t = {resp.overturning_time:.4f} s" if resp.overturned else "no overturning")
              + f" ({resp.overturning} rule"
              + (f", {resp.tail_duration:g} s of zero input after the record" if resp.tail_duration else "")
              + "); "
              f"energy balance error {resp.energy_balance_error:.2e}")
    con.print(f"least contact reaction {resp.pivot_reaction_min:.3g} of its weight ({resp.lift_off_contact})"
              + (f"; LIFTED OFF at t = {resp.lift_off_time:.4f} s" if resp.lifted_off else ""))
    for w in resp.validity:
        con.print(f"outside the model's validity domain (docs/physics.md): {w}")


@app.command(cls=PlainCommand)
def records(suite: Optional[str] = typer.Argument(None, help="far-field or near-field (default both)"),
            json_: bool = typer.Option(False, "--json", help="print JSON")):
    """The installed ground-motion suites (FEMA P695 far-field and near-field)."""
    from .io.output import dumps
    from .io.records import list_records

    rows = list_records(suite)
    if json_:
        print(dumps(rows))
        return
    from rich.table import Table
    table = Table(title="FEMA P695 records (also: \"El Centro\" = NF01a, \"Northridge\" = NF10a)")
    from rich.markup import escape
    for col in ("name", "suite", "event", "station", "component", "PGA [g]", "dt [s]", "npts"):
        table.add_column(escape(col))
    for r in rows:
        table.add_row(r["name"], r["suite"], r["event"], r["station"], str(r["component"]),
                      f"{r['pga']:.3f}", f"{r['dt']:g}", str(r["npts"]))
    _console().print(table)


@app.command(cls=PlainCommand)
def spectrum(spec: Path = typer.Argument(..., help="sweep specification (.json or .toml)"),
             out: Path = typer.Option(..., "--out", help="output folder (a rerun resumes from it)"),
             scheduler: Optional[str] = typer.Option(None, "--scheduler",
                                                     help="Dask scheduler address (tcp://host:8786)"),
             workers: Optional[int] = typer.Option(None, "--workers",
                                                   help="local worker processes (default: all cores)"),
             json_: bool = typer.Option(False, "--json", help="print JSON"),
             quiet: bool = typer.Option(False, "--quiet", "-q", help=QUIET_HELP)):
    """Response spectra (and overturning fragility) over a grid of systems and records."""
    from .io.output import dumps
    doc = spectrum_command(spec, out, scheduler=scheduler, workers=workers, progress=not (json_ or quiet))
    if json_:
        print(dumps(doc))
        return
    if quiet:
        return
    con = _console()
    rate = doc["analyses_per_second"]
    con.print(f"{doc['analyses']} analyses in {doc['chunks']} chunks ({doc['reused_chunks']} reused), "
              f"{doc['backend']} on {doc['workers']} worker(s), {doc['seconds']:.1f} s"
              + (f", {rate:,.0f} analyses/s" if rate else ""))
    for f in doc["files"]:
        con.print(f"wrote {f}")


def spectrum_command(spec_path, out_dir, scheduler=None, workers=None, *, client=None,
                     progress=True, figures=True) -> dict:
    """What ``rockflex spectrum SPEC --out DIR [--scheduler ADDRESS] [--workers N]`` does.

    Runs the sweep of ``spec_path`` (resuming from ``out_dir/chunks``), writes
    ``spectrum.nc`` (all analyses), ``summary.nc`` (statistics across records) with its
    table ``summary.csv`` and ``summary.xlsx``, the spectra figures, and — when the spec
    asks for it — ``fragility.nc``, ``fragility.csv``, ``fragility-records.csv``,
    ``fragility.xlsx`` (both tables) and the fragility figures. Returns a
    JSON-ready dict: ``out``, ``analyses``, ``chunks``, ``computed_chunks``,
    ``reused_chunks``, ``backend``, ``workers``, ``seconds``, ``analyses_per_second``,
    ``overturned_fraction``, ``files`` (and ``fragility``). ``figures=False`` skips the
    figures (about a second each).
    """
    from .plotting.spectra import write_spectra_figures
    from .studies.axes import whole
    from .studies.spec import load_spec
    from .studies.spectra import run_spectrum, summarize
    from .studies.store import write_netcdf
    from .studies.tables import write_fragility_workbook, write_summary_tables

    spec = load_spec(spec_path)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("out", f"not a folder: {out}")
    out.mkdir(parents=True, exist_ok=True)
    if workers is not None:
        whole("workers", workers, minimum=1)
    run = {"workers": workers, "scheduler": scheduler, "client": client, "progress": progress}
    ds, info = run_spectrum(spec, out=out, **run)
    summary = summarize(ds)
    files = [write_netcdf(ds, out / "spectrum.nc"), write_netcdf(summary, out / "summary.nc"),
             *write_summary_tables(summary, out)]
    if figures:
        files += write_spectra_figures(summary, out, ds)
    doc = {"out": str(out), "analyses": info["units"], "chunks": info["chunks"],
           "computed_chunks": info["computed_chunks"], "reused_chunks": info["reused_chunks"],
           "backend": info["backend"], "workers": info["workers"], "seconds": round(info["seconds"], 3),
           "analyses_per_second": None if info["rate"] is None else round(info["rate"], 1),
           "overturned_fraction": float(ds["overturned"].mean())}
    if spec.fragility is not None:
        from .studies.fragility import run_fragility, write_fragility_outputs
        fr, finfo = run_fragility(spec, out=out, **run)
        files += write_fragility_outputs(fr, out, figures=figures)
        files.append(write_fragility_workbook(fr, out))
        doc["fragility"] = {"searches": finfo["units"], "computed_chunks": finfo["computed_chunks"],
                            "reused_chunks": finfo["reused_chunks"], "seconds": round(finfo["seconds"], 3)}
        if fr["median_pga"].size == 1:
            doc["fragility"].update(median_pga=float(fr["median_pga"]), beta_pga=float(fr["beta_pga"]),
                                    median_sa=float(fr["median_sa"]), beta_sa=float(fr["beta_sa"]))
    doc["files"] = [str(f) for f in files]
    return doc


@app.command(cls=PlainCommand)
def opensees(system: str = typer.Argument(..., help="system file (.json/.toml) or preset name"),
             out: Path = typer.Option(..., "--out", help="the OpenSeesPy script to write (.py)"),
             contact_damping: Optional[float] = typer.Option(
                 None, "--contact-damping",
                 help="ζ of the contact dashpots (default 1 on a foundation, 0.1 on a podium; "
                      "0: plain elastic-no-tension springs)"),
             contact_ratio: float = typer.Option(20.0, "--contact-ratio",
                                                 help="contact stiffness as a multiple of the building's"),
             contact_stiffness: Optional[float] = typer.Option(
                 None, "--contact-stiffness", help="contact stiffness [N/m] (overrides --contact-ratio)"),
             gravity: Optional[str] = typer.Option(
                 None, "--gravity", help="linearized or p-delta (default: as the system's gravity)"),
             damping: str = typer.Option(
                 "links", "--damping",
                 help="links (rockflex's modal damping, exactly) or modal (OpenSees modalDamping)")):
    """Export a building on a rocking foundation or podium as a runnable OpenSeesPy script.

    `python model.py` prints the fixed-base periods as JSON; `python model.py --record FILE
    [--scale S] [--dt DT]` runs the time history (see docs/opensees.md)."""
    from .opensees import export_opensees

    s = _system(system)
    if out.suffix.lower() != ".py":
        raise InputError("out", f"the script must end in .py, got {out.name!r}")
    if not (out.parent if str(out.parent) else Path(".")).is_dir():
        raise InputError("out", f"folder does not exist: {out.parent}")
    export_opensees(s, out, contact_damping=contact_damping, contact_ratio=contact_ratio,
                    contact_stiffness=contact_stiffness, gravity=gravity, damping=damping)
    _console().print(f"wrote {out}")


@app.command(cls=PlainCommand)
def paper(out: Path = typer.Option(Path("paper-out"), "--out", help="folder for figures and the report"),
          quick: bool = typer.Option(False, "--quick", help="reduced grids and building counts (~1 min)"),
          el_centro: Optional[str] = typer.Option(None, "--el-centro",
                                                  help="record file or name replacing El Centro"),
          northridge: Optional[str] = typer.Option(None, "--northridge",
                                                   help="record file or name replacing Northridge"),
          no_suites: bool = typer.Option(False, "--no-suites",
                                         help="skip the FEMA P695 study beyond the paper"),
          workers: Optional[int] = typer.Option(None, "--workers",
                                                help="processes for the record suites (default: all cores)"),
          quiet: bool = typer.Option(False, "--quiet", "-q", help=QUIET_HELP)):
    """Rerun the paper's studies (§3–§5) and write figures, report.md/.html and results.json."""
    from .paper.report import run_paper

    if workers is not None and workers < 1:
        raise InputError("workers", f"must be at least 1, got {workers}")
    doc = run_paper(out, quick=quick, el_centro=el_centro, northridge=northridge, suites=not no_suites,
                    workers=workers, show_progress=not quiet)
    if quiet:
        return
    _console().print(f"wrote {doc['out']}/report.md, report.html, results.json and the figures "
                     f"({doc['results']['wall_time_seconds']:.1f} s)")


@app.command(cls=PlainCommand)
def assess(spec: Path = typer.Argument(..., help="assessment specification (.json or .toml)"),
           out: Path = typer.Option(..., "--out", help="output folder"),
           workers: Optional[int] = typer.Option(None, "--workers",
                                                 help="local worker processes (default: all cores)"),
           scheduler: Optional[str] = typer.Option(None, "--scheduler",
                                                   help="Dask scheduler address (tcp://host:8786)"),
           json_: bool = typer.Option(False, "--json", help="print the summary as JSON"),
           quiet: bool = typer.Option(False, "--quiet", "-q", help=QUIET_HELP)):
    """ASCE 7-16 Chapter 16 assessment: target spectrum, selected and scaled records, every
    record run, the §16.4.1 acceptance checks; writes assessment.json, report.html,
    assessment.xlsx and CSV tables (see docs/assess.md)."""
    from .io.output import dumps
    from .studies.assessment_report import assess as run_assess

    doc = run_assess(spec, out, workers=workers, scheduler=scheduler, progress=not (json_ or quiet))
    if json_:
        print(dumps(doc))
        return
    if quiet:
        return
    from rich.markup import escape
    from rich.table import Table
    table = Table(title=f"ASCE 7-16 §16.4.1 checks (Risk Category {doc['risk_category']}, "
                        f"{len(doc['records'])} records, {doc['model']} model)")
    for col in ("check", "limit", "value", "ok"):
        table.add_column(escape(col), justify="left" if col == "check" else "right")
    for name, c in doc["checks"].items():
        value = "unbounded" if c["value"] is None else f"{c['value']:.4g}"
        table.add_row(name, f"{c['limit']:.4g}", value, "pass" if c["ok"] else "FAIL")
    con = _console()
    if doc["records"]:                     # not for a collapse study alone
        con.print(table)
        con.print(("ACCEPTABLE" if doc["acceptable"] else "NOT ACCEPTABLE")
                  + f" — {doc['summary']['overturned_count']} overturned, "
                  f"{doc['summary']['unacceptable_count']} unacceptable response(s); "
                  f"{doc['backend']} on {doc['workers']} worker(s), {doc['seconds']:.1f} s")
    if "collapse" in doc:
        c = doc["collapse"]
        con.print(f"FEMA P695 ({c['sdc']}): S_CT = {c['S_CT']:.4g} g, S_MT = {c['S_MT']:.4g} g, ACMR = "
                  f"{c['ACMR']:.4g} vs {c['ACMR_limit']:.4g} acceptable: "
                  f"{'pass' if c['passes'] else 'FAIL'}; "
                  f"P(overturn | MCE) = {c['probability_mce']:.3g}")
    if "risk" in doc:
        con.print(f"annual frequency of overturning {doc['risk']['annual_frequency']:.3g}/yr, "
                  f"{doc['risk']['probability_50_years']:.3g} in 50 years")
    for note in doc["notes"]:
        con.print(f"note: {escape(note)}")
    for f in doc["files"]:
        con.print(f"wrote {escape(f)}")


@app.command(cls=PlainCommand)
def explore(port: int = typer.Option(8050, "--port", help="port to listen on (0: any free port)"),
            host: str = typer.Option("127.0.0.1", "--host",
                                     help="address to bind (default: this machine only)"),
            no_browser: bool = typer.Option(False, "--no-browser", help="do not open a browser")):
    """A local web page: pick a building, a base, a record and a scale; see the full model
    and the 2DOF respond at once (docs/explore.md). Ctrl-C stops it."""
    from .explore import serve
    serve(host, port, open_browser=not no_browser)


@app.command(cls=PlainCommand)
def design(spec: Path = typer.Argument(..., help="design specification (.json or .toml): an assess spec "
                                                "plus vary {field, range, seek}"),
           out: Path = typer.Option(..., "--out", help="output folder"),
           workers: Optional[int] = typer.Option(None, "--workers",
                                                 help="local worker processes (default: all cores)"),
           scheduler: Optional[str] = typer.Option(None, "--scheduler",
                                                   help="Dask scheduler address (tcp://host:8786)"),
           json_: bool = typer.Option(False, "--json", help="print design.json"),
           quiet: bool = typer.Option(False, "--quiet", "-q", help=QUIET_HELP)):
    """Sizing: the smallest (or largest) value of one system field meeting every criterion
    of an assessment (and ACMR, P(overturn | MCE), annual frequency); writes design.json,
    design-curve.png, report.html and design.xlsx (see docs/design.md)."""
    from .io.output import dumps
    from .studies.design_report import design as run_design

    doc = run_design(spec, out, workers=workers, scheduler=scheduler, progress=not (json_ or quiet))
    if json_:
        print(dumps(doc))
        return
    if quiet:
        return
    con = _console()
    answer = "none in the range" if doc["value"] is None else f"{doc['value']:.5g}"
    con.print(f"{doc['field']} ({doc['seek']}): {answer} — {doc['run']['evaluations']} assessments, "
              f"{doc['seconds']:.1f} s")
    for name, c in doc["criteria"].items():
        value = "unbounded" if c["value"] is None else f"{c['value']:.4g}"
        con.print(f"  {name}: {value} (limit {c['limit']:.4g}) {'pass' if c['ok'] else 'FAIL'}")
    for note in doc["notes"]:
        con.print(f"note: {note}", markup=False)
    for f in doc["files"]:
        con.print(f"wrote {f}", markup=False)


def main(argv=None) -> int:
    """Entry point: runs the app, turning every error into one line; returns the exit
    status (the console script passes it to ``sys.exit``)."""
    try:
        app(args=argv, prog_name="rockflex", standalone_mode=False)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return _exit(2)
    except typer.Exit as exc:
        return _exit(exc.exit_code)
    except SystemExit as exc:              # typer's completion options end by sys.exit
        return _exit(exc.code if isinstance(exc.code, int) else int(exc.code is not None))
    except typer.Abort:
        print("error: aborted", file=sys.stderr)
        return _exit(1)
    except _click_exc.NoArgsIsHelpError as exc:
        print(exc.ctx.get_help() if getattr(exc, "ctx", None) else str(exc))
        return _exit(2)
    except _click_exc.ClickException as exc:
        print(f"error: {exc.format_message()}", file=sys.stderr)
        return _exit(2)
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return _exit(130)
    except Exception as exc:  # an internal fault: one line, status 1
        print(f"internal error: {exc.__class__.__name__}: {exc}", file=sys.stderr)
        return _exit(1)
    return _exit(0)


def _exit(code: int) -> int:
    return code


def console_main() -> None:
    """The ``rockflex`` program (the console script, ``python -m rockflex``): :func:`main` on
    the command line, then exit with its status. Before exiting it freezes the garbage
    collector (``gc.freeze``): every object left dies with the process, and the
    interpreter's finalization would otherwise traverse them all in several full
    collections — 0.3–0.4 s after a simulation, a fifth of the command. ``atexit``
    handlers, open files and threads end as usual."""
    code = main()
    import gc
    gc.freeze()
    sys.exit(code)


if __name__ == "__main__":
    console_main()
