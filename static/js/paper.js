/* Paper page: fetch each case's regenerated figure in turn (the server runs the model) and draw it. */
"use strict";

(async function () {
  for (const el of document.querySelectorAll(".paper-chart")) {
    BDS.chartMessage(el, "regenerating with the model…", "muted");
    const query = el.dataset.measure ? `?measure=${encodeURIComponent(el.dataset.measure)}` : "";
    await BDS.drawChart(el, `/paper/${encodeURIComponent(el.dataset.case)}/figure.json${query}`);
  }
})();
