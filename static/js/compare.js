/* Compare view: loss against preload of every compared analysis on one chart. */
"use strict";

(async function () {
  const root = document.getElementById("compare");
  if (!root) return;
  const chart = document.getElementById("chart-compare-preload");
  try {
    const results = await Promise.all(root.dataset.jobs.split(",").map((id) => BDS.api(`jobs/${id}/result`)));
    const entries = results.map((r) => {
      const payload = r.payload;
      const section = payload.kind === "recommend" ? payload : (payload.sections || {}).recommend;
      const version = r.inputs && r.inputs.name ? r.inputs.name : `well ${r.well_id}`;
      return { label: `${version} (${new Date(r.created_at).toLocaleTimeString()})`, rec: section ? section.result : null };
    });
    await BDS.plot(chart, () => BDS.figures.comparePreload(entries));
  } catch (err) {
    BDS.chartMessage(chart, `Could not load the compared results: ${BDS.problemText(err)}`);
  }
})();
