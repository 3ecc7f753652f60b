/* Compare view: loss against preload of every compared analysis, one chart built by the server. */
"use strict";

(function () {
  const root = document.getElementById("compare");
  if (!root) return;
  BDS.drawChart(document.getElementById("chart-compare-preload"),
    `/compare/figure.json?jobs=${encodeURIComponent(root.dataset.jobs)}`);
})();
