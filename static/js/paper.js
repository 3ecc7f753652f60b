/* Paper page: fetch each case's regenerated figure in turn and draw it. */
"use strict";

(async function () {
  const F = BDS.figures;
  const builders = {
    simulate: (p) => F.timeSeries(p, null),
    amplitude_frequency: (p) => F.amplitudeFrequency(p.result, "A_theta1", "Driving pulley angle amplitude"),
    energy_vs_preload: (p) => F.energyPreloadPaper(p.result),
    energy_vs_load: (p) => F.energyLoad(p.result),
  };
  for (const el of document.querySelectorAll(".paper-chart")) {
    BDS.chartMessage(el, "regenerating with the model…", "muted");
    try {
      const payload = await BDS.api(`/paper/${el.dataset.case}/figure.json`);
      await BDS.plot(el, () => builders[el.dataset.kind](payload));
    } catch (err) {
      BDS.chartMessage(el, `Could not regenerate this figure: ${BDS.problemText(err)}`);
    }
  }
})();
