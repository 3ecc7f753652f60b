"""The dashboard in a real browser: Debian chromium driven by Playwright against ``bds serve``.

Every test runs on a page that fails on console errors and on any request leaving 127.0.0.1
(see ``browser_conftest.py``); each page's screenshot lands in the folder printed at start.
"""

from __future__ import annotations

import re
import time

import pytest
from playwright.sync_api import expect

from app.schemas import example_wells

pytestmark = pytest.mark.browser
pytest_plugins = ("browser_conftest",)  # live_server, chromium, ui, ... fixtures
REPORT_TIMEOUT = 90_000  # [ms] a quick full report takes about 20 s on one free core
BATCH_TIMEOUT = 60_000  # [ms] one recommend job takes about 8 s


def shoot(page, screenshot_dir, name: str) -> None:
    page.screenshot(path=screenshot_dir / f"{name}.png", full_page=True)


def legend_names(page, selector: str) -> set[str]:
    """Trace names of a drawn Plotly chart, read from its rendered SVG legend."""
    return set(page.locator(f"{selector} svg .legend .legendtext").all_text_contents())


def expect_drawn(page, selector: str) -> None:
    expect(page.locator(f"{selector} svg.main-svg").first).to_be_attached()
    assert page.locator(selector).get_attribute("data-state") == "drawn"


def api_json(page, path: str):
    response = page.request.get(f"/api/v1/{path}")
    assert response.ok, response.text()
    return response.json()


# ---- fleet --------------------------------------------------------------------------------
def test_fleet_lists_example_wells_sorts_and_filters(ui, synthetic_well, screenshot_dir):
    ui.goto("/")
    rows = ui.locator("#fleet-table tbody tr")
    names = [example.name for example in example_wells()]
    expect(rows).to_have_count(len(names) + 1)  # the examples plus the synthetic test well
    shown = rows.locator("td:first-child a").all_text_contents()
    assert sorted(shown) == sorted([*names, synthetic_well["name"]])

    ui.locator('button[data-sort="name"]').click()
    assert rows.locator("td:first-child a").all_text_contents() == sorted(shown, key=str.lower)
    ui.locator('button[data-sort="name"]').click()
    assert rows.locator("td:first-child a").all_text_contents() == sorted(
        shown, key=str.lower, reverse=True
    )

    ui.get_by_label("Filter").fill("14-2")
    expect(ui.locator("#fleet-table tbody tr:visible")).to_have_count(1)
    expect(ui.locator("#fleet-count")).to_have_text(f"1 of {len(names) + 1} wells")
    assert ui.locator("#export-csv").get_attribute("href") == "/fleet.csv?q=14-2"
    csv_text = ui.request.get("/fleet.csv?q=14-2").text()
    assert csv_text.splitlines()[1].split(",")[1] == "Permian 14-2"
    expect(ui.locator("#saving-chart .chart-msg")).to_contain_text("No well has a recommendation")
    shoot(ui, screenshot_dir, "fleet")


# ---- well editor ------------------------------------------------------------------------------
def test_invalid_values_show_the_api_message_next_to_the_field(ui, synthetic_well):
    ui.watched.expect_error("status of 422")  # the rejected save
    ui.goto(f"/wells/{synthetic_well['id']}")
    ui.get_by_label("Belt Count").fill("50")
    ui.get_by_label("Motor Sheave Diameter").fill("abc")
    ui.get_by_role("button", name="Save (new version)").click()
    # Client-side check first: the non-number is caught before anything is sent.
    expect(ui.locator("#f-drive-motor_sheave_diameter-msg")).to_have_text('"abc" is not a number')
    expect(ui.locator("#form-message")).to_have_text("fix the marked fields first")

    ui.get_by_label("Motor Sheave Diameter").fill("5")  # metres: outside [0.03, 1.5]
    ui.get_by_role("button", name="Save (new version)").click()
    diameter = ui.locator("#f-drive-motor_sheave_diameter-msg")
    expect(diameter).to_contain_text("outside the allowed range")
    expect(ui.locator("#f-drive-belt_count-msg")).to_contain_text("less than or equal to 20")
    expect(ui.get_by_label("Belt Count")).to_have_attribute("aria-invalid", "true")
    well = api_json(ui, f"wells/{synthetic_well['id']}")
    assert well["version"] == synthetic_well["version"], "a rejected edit must not save"


def test_oilfield_units_display_and_save_a_new_version(ui, live_server, screenshot_dir):
    with live_server.api() as api:
        well = next(w for w in api.get("/wells").json()["items"] if w["name"] == "Spraberry 22-1")
    ui.goto(f"/wells/{well['id']}")
    diameter = ui.get_by_label("Motor Sheave Diameter")
    si_value = well["config"]["drive"]["motor_sheave_diameter"]
    expect(diameter).to_have_value(f"{float(f'{si_value:.6g}'):g}")
    ui.get_by_label("Oilfield").check()
    # Exact inch conversion (0.0254 m/in), shown to six significant digits.
    expect(diameter).to_have_value(f"{float(f'{si_value / 0.0254:.6g}'):g}")
    expect(ui.locator("#f-drive-motor_sheave_diameter-unit")).to_have_text("in")
    diameter.fill("10")
    ui.get_by_role("button", name="Save (new version)").click()
    expect(ui.locator("#form-message")).to_have_text(f"saved as version {well['version'] + 1}")
    saved = api_json(ui, f"wells/{well['id']}")
    assert saved["config"]["drive"]["motor_sheave_diameter"] == pytest.approx(0.254, rel=1e-12)
    # Untouched fields keep their stored value exactly (only edited inputs are sent).
    assert saved["config"]["motor"] == well["config"]["motor"]
    shoot(ui, screenshot_dir, "well-editor-oilfield")


# ---- full report ------------------------------------------------------------------------------
def _progress_seen(page) -> list[float]:
    """Progress values the bar showed while the job ran (sampled every 100 ms)."""
    values = []
    deadline = time.monotonic() + REPORT_TIMEOUT / 1000
    while time.monotonic() < deadline:
        if page.locator("#results").is_visible() or page.locator("#report-error").is_visible():
            break
        if page.locator("#report-status").is_visible():
            values.append(float(page.locator("#report-progress").evaluate("p => p.value")))
        page.wait_for_timeout(100)
    return values


def test_full_report_shows_progress_then_charts_and_the_apis_numbers(
    ui, synthetic_well, screenshot_dir
):
    ui.goto(f"/wells/{synthetic_well['id']}")
    ui.get_by_label("Resolution").select_option("quick")
    ui.get_by_role("button", name="Run full report").click()
    progress = _progress_seen(ui)
    assert any(0 < p < 1 for p in progress), f"no intermediate progress shown: {progress[:5]}"
    assert progress == sorted(progress), "progress must not go backwards"
    expect(ui.locator("#results")).to_be_visible(timeout=REPORT_TIMEOUT)
    expect(ui.locator("#report-error")).to_be_hidden()

    expected_traces = {
        "#chart-af-driving": {"up sweep", "down sweep"},
        "#chart-af-driven": {"up sweep", "down sweep"},
        "#chart-energy-preload": {"loss", "η_ec (paper Eq. 21)", "feasible band",
                                  "near-optimal band", "slip threshold", "current setting",
                                  "recommended"},
        "#chart-energy-load": {"loss", "η_ec (paper Eq. 21)"},
        "#chart-stiffness": {"up sweep", "down sweep"},
        "#chart-time-series": {"ω1 motor pulley", "ω2 gearbox pulley", "F1 tight side",
                               "F2 slack side", "α slip angle", "M_ed motor",
                               "M_bf at the driven pulley"},
    }  # fmt: skip
    for selector, names in expected_traces.items():
        expect_drawn(ui, selector)
        assert names <= legend_names(ui, selector), selector

    job_id = ui.locator("#results").get_attribute("data-job")
    rec = api_json(ui, f"jobs/{job_id}/result")["payload"]["sections"]["recommend"]["result"]
    card = {key: ui.locator(f'#rec-card [data-rec="{key}"]').text_content() for key in (
        "centre_distance", "move", "loss_percent", "current_loss_percent", "yearly_energy_saving",
        "yearly_money_saving", "slip_margin", "preload")}  # fmt: skip
    # The card shows the API's numbers at the stated display precision.
    assert card["centre_distance"] == f"{rec['centre_distance'] * 1e3:,.1f}"
    assert card["move"] == f"{rec['move'] * 1e3:+,.1f}"
    assert card["loss_percent"] == f"{rec['loss_percent']:.2f}"
    assert card["current_loss_percent"] == f"{rec['current_loss_percent']:.2f}"
    assert card["yearly_energy_saving"] == f"{rec['yearly_energy_saving']:,.0f}"
    assert card["yearly_money_saving"] == f"{rec['yearly_money_saving']:,.2f}"
    assert card["slip_margin"] == f"{rec['slip_margin']:.2f}"
    assert card["preload"] == f"{rec['preload']:,.0f}"
    headline = ui.locator("#rec-headline").text_content()
    assert f"{rec['centre_distance'] * 1e3:,.1f} mm" in headline
    # the history section refreshes itself: the new report is there, ready to show or compare
    ui.wait_for_selector(f'.show-job[data-job="{job_id}"]', timeout=10_000)
    assert ui.locator(f'.compare-pick[value="{job_id}"]').count() == 1
    shoot(ui, screenshot_dir, "well-report")


# ---- batch, compare, paper --------------------------------------------------------------------
def test_batch_from_the_fleet_shows_progress_and_fills_the_row(ui, synthetic_well, screenshot_dir):
    ui.goto("/")
    ui.get_by_label("Filter").fill(synthetic_well["name"])
    expect(ui.locator("#fleet-table tbody tr:visible")).to_have_count(1)
    ui.get_by_role("button", name="Run batch on shown wells").click()
    expect(ui.locator("#batch-status")).to_be_visible()
    expect(ui.locator("#batch-text")).to_contain_text("%", timeout=BATCH_TIMEOUT)
    ui.wait_for_url(re.compile(r"/\?q="), timeout=BATCH_TIMEOUT)  # reloads with the filter kept
    row = ui.locator(f'#fleet-table tbody tr[data-well-id="{synthetic_well["id"]}"]')
    expect(row.locator('[data-col="status"]')).to_have_text("succeeded")
    well = api_json(ui, f"wells/{synthetic_well['id']}")
    rec = api_json(ui, f"jobs/{well['latest_job_id']}/result")["payload"]["result"]
    expect(row.locator('[data-col="move"]')).to_have_text(f"{rec['move'] * 1e3:,.1f}")
    expect(row.locator('[data-col="loss"]')).to_have_text(f"{rec['current_loss_percent']:,.2f}")
    expect_drawn(ui, "#saving-chart")
    shoot(ui, screenshot_dir, "fleet-after-batch")


def test_compare_two_analyses_side_by_side(ui, synthetic_well, screenshot_dir):
    jobs = api_json(ui, f"jobs?well_id={synthetic_well['id']}&status=succeeded")["items"]
    if len(jobs) < 2:
        pytest.skip("needs the report and batch tests' analyses")  # run in file order
    ids = [j["id"] for j in jobs[:2]]
    ui.goto(f"/compare?jobs={','.join(ids)}")
    expect(ui.locator("table.compare thead th")).to_have_count(3)
    expect_drawn(ui, "#chart-compare-preload")
    assert len(legend_names(ui, "#chart-compare-preload")) >= 2
    shoot(ui, screenshot_dir, "compare")


def test_paper_page_regenerates_every_case(ui, screenshot_dir):
    ui.goto("/paper")
    charts = ui.locator(".paper-chart")
    expect(charts).to_have_count(6)
    for i in range(6):
        expect(charts.nth(i).locator("svg.main-svg").first).to_be_attached(timeout=30_000)
    assert {"up sweep", "down sweep"} <= legend_names(ui, "#paper-sec323")
    assert "loss" in legend_names(ui, "#paper-sec41")
    shoot(ui, screenshot_dir, "paper")


def test_unknown_well_is_an_error_page_and_tablet_layout_fits(ui, synthetic_well, screenshot_dir):
    ui.watched.expect_error("status of 404")
    response = ui.goto("/wells/999999")
    assert response.status == 404
    expect(ui.get_by_role("alert")).to_have_text("well 999999 does not exist")
    ui.set_viewport_size({"width": 820, "height": 1180})  # tablet portrait
    ui.goto(f"/wells/{synthetic_well['id']}")
    width = ui.evaluate("document.documentElement.scrollWidth")
    assert width <= 820, f"page scrolls sideways on a tablet: {width} px"
    shoot(ui, screenshot_dir, "well-tablet")
