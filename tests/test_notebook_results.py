"""Results in a notebook: the HTML tables Jupyter shows (``_repr_html_``), ``Response.plot()``
and the series as a pandas DataFrame and an xarray Dataset — each checked against the
quantities it shows, computed independently where they can be (the base shear from the
floor stiffness matrix instead of the modal sums, the θ peak from the series)."""
from __future__ import annotations

import html.parser

import numpy as np
import pytest

import rockflex as rf
from rockflex.display import cell, html_table
from rockflex.studies import assessment as A


class _Cells(html.parser.HTMLParser):
    """The text of every <td>/<th> cell and the caption of an HTML table."""

    def __init__(self, text: str):
        super().__init__()
        self.rows, self.caption, self._in = [], "", None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        if tag == "tr":
            self.rows.append([])
        elif tag in ("td", "th", "caption"):
            self._in = tag
            if tag != "caption":
                self.rows[-1].append("")

    def handle_endtag(self, tag):
        self._in = None

    def handle_data(self, data):
        if self._in == "caption":
            self.caption += data
        elif self._in:
            self.rows[-1][-1] += data


@pytest.fixture(scope="module")
def system():
    return rf.system_from_dict(rf.preset("section4-foundation"))


@pytest.fixture(scope="module")
def full(system):
    return rf.simulate(system, rf.get_record("El Centro"), model="full", scale=2.0)


def test_html_table_escapes_and_formats():
    t = _Cells(html_table([("<θ>", 1.234567, None, True)], header=("a&b",), caption="x < y"))
    assert t.caption == "x < y" and t.rows == [["a&b"], ["<θ>", "1.235", "—", "yes"]]
    assert "<θ>" not in html_table([("<θ>",)])                       # escaped in the markup
    assert cell(3) == "3" and cell(2.5e-7) == "2.5e-07"


def test_response_html_shows_its_peaks(full):
    t = _Cells(full._repr_html_())
    values = dict(t.rows[1:])
    assert values["θ_max [rad]"] == f"{full.theta_max:.4g}"
    assert values["θ_max / θ_ov"] == f"{full.theta_max / full.hybrid.system.overturning_angle:.4g}"
    assert values["base shear max [N]"] == f"{full.base_shear_max:.4g}"
    assert values["uplifts / impacts"] == f"{full.uplifts} / {full.impacts}"
    assert values["overturned"] == "no" and not full.overturned
    assert "El Centro" in t.caption and "full model, 10 modes" in t.caption


def test_dataframe_series_against_independent_quantities(system, full):
    df = full.to_dataframe()
    assert df.index.name == "time" and len(df) == full.time.size
    np.testing.assert_array_equal(df.index.values, full.time)
    # the peak the integrator reports is the peak of the series it returns
    assert np.max(np.abs(df["theta"])) == pytest.approx(full.theta_max, rel=1e-9)
    assert np.max(np.abs(df["roof_displacement"])) == pytest.approx(full.roof_displacement_max, rel=1e-9)
    # base shear ιᵀ k_s u_s from the floor stiffness matrix, not from the modal sums
    u = full.story_displacements
    shear = (u @ system.building.stiffness).sum(axis=1)
    np.testing.assert_allclose(df["base_shear"], shear, rtol=1e-8, atol=1e-8 * np.abs(shear).max())
    assert set(df["pivot"].unique()) <= {-1, 0, 1} and (df["pivot"] != 0).any()
    assert df.attrs["units"]["theta"] == "rad" and df.attrs["units"]["base_shear"] == "N"


def test_xarray_matches_the_dataframe_and_the_summary(full):
    ds = full.to_xarray()
    df = full.to_dataframe()
    assert ds.sizes == {"time": full.time.size, "story": 10}
    for k in df.columns:
        np.testing.assert_array_equal(ds[k].values, df[k].values)
    np.testing.assert_allclose(ds["story_displacements"].values[:, -1], ds["roof_displacement"].values,
                               rtol=1e-12, atol=1e-15)
    assert ds["theta"].attrs["units"] == "rad" and ds["time"].attrs["units"] == "s"
    assert ds.attrs["theta_max"] == full.theta_max and ds.attrs["overturned"] == 0
    assert ds.attrs["record"] == "El Centro"
    ds.to_netcdf(engine="scipy")                                         # attributes a file can keep


def test_series_off_is_a_one_line_error(system):
    r = rf.simulate(system, rf.get_record("El Centro"), series=False)
    with pytest.raises(rf.InputError, match="^series: "):
        r.to_dataframe()


def test_plot_returns_a_figure_of_the_series(full):
    import matplotlib
    from matplotlib.figure import Figure
    backend = matplotlib.get_backend()
    fig = full.plot()
    assert isinstance(fig, Figure) and len(fig.axes) == 3
    line = fig.axes[0].get_lines()[0]
    np.testing.assert_array_equal(line.get_xdata(), full.time)
    np.testing.assert_allclose(line.get_ydata(), full.theta * 1e3)
    np.testing.assert_allclose(fig.axes[2].get_lines()[0].get_ydata(), full.base_shear / 1e3)
    assert matplotlib.get_backend() == backend                           # a notebook keeps its backend
    assert fig.axes[0].get_title().startswith("full model (10 modes)")


def test_uplifted_modes_html_is_the_mode_table(system):
    up = rf.uplifted_modes(system)
    t = _Cells(up._repr_html_())
    assert t.rows[0] == ["mode", "ω [rad/s]", "T [s]", "ω* [rad/s]", "T* [s]", "ω*/ω"]
    assert len(t.rows) == 1 + system.building.stories
    for n, row in enumerate(t.rows[1:]):
        assert row[0] == str(n + 1)
        assert row[1] == f"{system.building.modes.frequencies[n]:.4g}"
        assert row[5] == f"{up.ratios[n]:.4g}" and up.ratios[n] > 1.0     # uplift stiffens (§2.5)
    assert f"{system.p2:.4g}" in t.caption


def test_assessment_html_lists_every_check():
    from pathlib import Path
    spec = Path(__file__).resolve().parents[1] / "examples" / "assess-foundation.json"
    res = A.run_assessment(spec, workers=1)
    t = _Cells(res._repr_html_())
    assert t.rows[0] == ["check", "limit", "value", "ok"]
    shown = {row[0]: row[1:] for row in t.rows[1:]}
    assert set(shown) == set(res.checks)
    for name, c in res.checks.items():
        assert shown[name][0] == cell(c["limit"]) and shown[name][2] == ("pass" if c["ok"] else "FAIL")
    assert ("NOT ACCEPTABLE" in t.caption) is (not res.acceptable)


def test_plot_shows_in_ipython_without_pyplot(full):
    """In IPython where pyplot was never imported (so ``%matplotlib inline`` never ran),
    the Figure ``plot()`` returns still shows as an image; a format already chosen stays."""
    pytest.importorskip("IPython", reason="IPython is not installed")
    from IPython.core.interactiveshell import InteractiveShell
    from matplotlib.figure import Figure
    shell = InteractiveShell.instance()
    try:
        png = shell.display_formatter.formatters["image/png"]
        png.type_printers.pop(Figure, None)
        svg = shell.display_formatter.formatters["image/svg+xml"]
        svg.type_printers.pop(Figure, None)
        data, _ = shell.display_formatter.format(Figure())
        assert "image/png" not in data                                   # the state the test starts from
        data, _ = shell.display_formatter.format(full.plot())
        import base64
        assert base64.b64decode(data["image/png"])[:4] == b"\x89PNG"
        png.type_printers.pop(Figure)
        svg.for_type(Figure, lambda fig: "<svg/>")                       # the user chose SVG
        data, _ = shell.display_formatter.format(full.plot())
        assert "image/png" not in data and data["image/svg+xml"] == "<svg/>"
    finally:
        InteractiveShell.clear_instance()
