/* Fleet page: sort and filter the table, run a batch with live progress, saving chart, CSV link. */
"use strict";

(function () {
  const $ = (id) => document.getElementById(id);
  const table = $("fleet-table");
  const body = table.tBodies[0];
  const filter = $("fleet-filter");

  const rows = () => [...body.rows];
  const visible = () => rows().filter((r) => !r.hidden);

  function applyFilter() {
    const q = filter.value.trim().toLowerCase();
    for (const row of rows()) {
      const text = [row.dataset.name, row.dataset.field, row.dataset.unit, row.dataset.status].join(" ").toLowerCase();
      row.hidden = q !== "" && !text.includes(q);
    }
    $("fleet-count").textContent = `${visible().length} of ${rows().length} wells`;
    $("export-csv").href = q ? `/fleet.csv?q=${encodeURIComponent(q)}` : "/fleet.csv";
    drawSavings();
  }

  function sortBy(button) {
    const key = button.dataset.sort;
    const numeric = button.dataset.type === "number";
    const th = button.closest("th");
    const ascending = th.getAttribute("aria-sort") !== "ascending";
    for (const other of table.tHead.querySelectorAll("th")) other.removeAttribute("aria-sort");
    th.setAttribute("aria-sort", ascending ? "ascending" : "descending");
    const value = (row) => (numeric ? (row.dataset[key] === "" ? null : Number(row.dataset[key])) : row.dataset[key].toLowerCase());
    const sorted = rows().sort((a, b) => {
      const va = value(a), vb = value(b);
      if (va === vb) return 0;
      if (va === null) return 1; // missing figures last in both directions
      if (vb === null) return -1;
      return (va < vb ? -1 : 1) * (ascending ? 1 : -1);
    });
    body.append(...sorted);
    drawSavings();
  }

  let drawn = 0; // only the latest request draws (filtering fires one per keystroke)

  /** The saving chart of the shown wells in table order, built by the server. */
  async function drawSavings() {
    const request = ++drawn;
    const ids = visible().map((r) => r.dataset.wellId).join(",");
    try {
      const figure = await BDS.api(`/fleet/savings.json?wells=${ids}`);
      if (request === drawn) await BDS.plot($("saving-chart"), figure);
    } catch (err) {
      if (request === drawn) BDS.chartMessage($("saving-chart"), `Could not load the saving chart: ${BDS.problemText(err)}`);
    }
  }

  function showRowStatus(batch) {
    for (const entry of batch.rows || []) {
      const row = body.querySelector(`tr[data-well-id="${entry.well_id}"]`);
      if (!row) continue;
      row.dataset.status = entry.status;
      const badge = row.querySelector('[data-col="status"] .badge');
      badge.textContent = entry.status;
      badge.className = `badge ${entry.status}`;
    }
  }

  async function runBatch() {
    const ids = visible().map((r) => Number(r.dataset.wellId));
    const error = $("fleet-error");
    BDS.showMessage(error, "");
    if (!ids.length) {
      BDS.showMessage(error, "No well is shown: clear the filter first.");
      return;
    }
    $("run-batch").disabled = true;
    $("batch-status").hidden = false;
    try {
      const batch = await BDS.api("batches", { json: { well_ids: ids, analyses: ["recommend"] } });
      const final = await BDS.watchJob(batch.id, async (job) => {
        $("batch-progress").value = job.progress;
        $("batch-text").textContent = `${job.status}: ${Math.round(job.progress * 100)} % of ${ids.length} wells`;
        showRowStatus(await BDS.api(`batches/${batch.id}`));
      });
      const summary = await BDS.api(`batches/${batch.id}`);
      showRowStatus(summary);
      const failed = summary.rows.filter((r) => r.status !== "succeeded");
      $("batch-text").textContent = `${final.status}: ${summary.rows.length - failed.length} of ${summary.rows.length} wells done` +
        (failed.length ? `; ${failed.map((r) => `${r.well_name}: ${r.error || r.status}`).join("; ")}` : "");
      if (!failed.length) {
        const q = filter.value.trim();
        window.location.assign(q ? `/?q=${encodeURIComponent(q)}` : "/");
      }
    } catch (err) {
      BDS.showMessage(error, `The batch could not run: ${BDS.problemText(err)}`);
    } finally {
      $("run-batch").disabled = false;
    }
  }

  for (const button of table.tHead.querySelectorAll("button[data-sort]")) button.addEventListener("click", () => sortBy(button));
  filter.addEventListener("input", applyFilter);
  $("run-batch").addEventListener("click", runBatch);
  applyFilter();
})();
