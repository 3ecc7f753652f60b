/* Paper page: fetch each case's regenerated figure in turn and draw it. */
"use strict";

(async function () {
  const F = BDS.figures;
  const builders = {
    simulate: (p) => F.timeSeries(p, null),
    amplitude_frequency: (p) => {
      const fig = F.amplitudeFrequency(p.result, "A_theta1", "Driving pulley angle amplitude");
      const driven = F.amplitudeFrequency(p.result, "A_theta2", "").data.map((t) => ({ ...t, name: `${t.name}, θ2`, yaxis: "y2" }));
      fig.data = [...fig.data.map((t) => ({ ...t, name: `${t.name}, θ1` })), ...driven];
      fig.layout.yaxis2 = { title: { text: "A_θ2 [rad]" }, overlaying: "y", side: "right" };
      fig.layout.title.text = "Pulley angle amplitudes θ1 (left) and θ2 (right)";
      return fig;
    },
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
