/* The well editor: SI/oilfield display units, inline validation from problem+json, save (PUT). */
"use strict";

(function () {
  const LOAD_KINDS = ["synthetic", "card_shape"];

  function system(form) {
    return form.querySelector('input[name="units"]:checked').value;
  }

  /** Six significant digits, without trailing zeros. */
  function display(value) {
    return value === "" || value === null ? "" : String(Number(Number(value).toPrecision(6)));
  }

  function quantityInputs(form) {
    return [...form.querySelectorAll("input[data-si-value]")];
  }

  /** Show every quantity in the chosen unit system (from the SI value kept in data-si-value). */
  function applyUnits(form) {
    const sys = system(form);
    for (const input of quantityInputs(form)) {
      const unit = input.dataset[`unit${sys === "si" ? "Si" : "Field"}`];
      const factor = Number(input.dataset[`factor${sys === "si" ? "Si" : "Field"}`] || 1);
      const unitLabel = document.getElementById(`${input.id}-unit`);
      if (unitLabel && unit) unitLabel.textContent = unit;
      if (input.dataset.siValue !== "" && input.getAttribute("aria-invalid") !== "true") {
        input.value = display(Number(input.dataset.siValue) / factor);
      }
    }
  }

  function currentUnit(form, input) {
    const key = system(form) === "si" ? "Si" : "Field";
    return { unit: input.dataset[`unit${key}`], factor: Number(input.dataset[`factor${key}`] || 1) };
  }

  function fieldMessage(path) {
    const field = document.querySelector(`.field[data-path="${CSS.escape(path)}"]`);
    return field ? { field, msg: field.querySelector(".field-msg"), input: field.querySelector("input, select") } : null;
  }

  function clearMessages(form) {
    for (const el of form.querySelectorAll(".field-msg")) el.textContent = "";
    for (const el of form.querySelectorAll("[aria-invalid]")) el.removeAttribute("aria-invalid");
  }

  /** Put each problem+json error next to its field (or its section, or the form). */
  function showErrors(form, problem, formMessage) {
    const leftovers = [];
    for (const error of problem.errors || []) {
      let loc = (error.loc || []).filter((p) => p !== "body");
      if (loc[0] === "load" && LOAD_KINDS.includes(loc[1])) loc = ["load", ...loc.slice(2)];
      const text = (error.msg || "").replace(/^Value error, /, "") +
        (error.allowed_range ? ` (allowed ${error.allowed_range} ${error.unit || ""})` : "");
      const target = loc.length > 1 ? fieldMessage(loc.join(".")) : null;
      const section = form.querySelector(`[data-section-msg="${CSS.escape(String(loc[0] || ""))}"]`);
      if (target) {
        target.msg.textContent = text;
        target.input.setAttribute("aria-invalid", "true");
      } else if (section) {
        section.textContent = text;
      } else {
        leftovers.push(text);
      }
    }
    BDS.showMessage(formMessage, leftovers.length ? leftovers.join("; ") : problem.detail || "not saved");
  }

  /** Check one input as the user types: numbers must parse. */
  function checkInput(form, input) {
    const target = fieldMessage(input.name);
    if (!target || !input.dataset.kind) return true;
    const text = input.value.trim();
    let message = "";
    if (text === "" && !input.dataset.optional) message = "a value is required";
    else if (text !== "" && !Number.isFinite(Number(text))) message = `"${text}" is not a number`;
    else if (input.dataset.kind === "integer" && text !== "" && !Number.isInteger(Number(text))) message = "a whole number is required";
    target.msg.textContent = message;
    if (message) input.setAttribute("aria-invalid", "true");
    else {
      input.removeAttribute("aria-invalid");
      const { factor } = currentUnit(form, input);
      input.dataset.siValue = text === "" ? "" : String(Number(text) * factor);
    }
    return !message;
  }

  function setPath(target, path, value) {
    const keys = path.split(".");
    let node = target;
    for (const key of keys.slice(0, -1)) node = node[key] = node[key] && typeof node[key] === "object" ? node[key] : {};
    if (value === undefined) delete node[keys[keys.length - 1]];
    else node[keys[keys.length - 1]] = value;
  }

  function inputValue(form, input) {
    const text = input.value.trim();
    if (!input.dataset.kind) return text;
    if (text === "") return input.dataset.optional ? null : undefined;
    if (input.dataset.kind === "integer") return Number(text);
    const { unit } = currentUnit(form, input);
    return unit ? { value: Number(text), unit } : Number(text);
  }

  /** The stored configuration with the edited inputs applied (edited ones only, so untouched
      values keep full precision). */
  function edited(form, stored) {
    const config = structuredClone(stored);
    const kindSelect = form.querySelector('[name="load.kind"]');
    const kind = kindSelect ? kindSelect.value : null;
    if (kind && kind !== (stored.load || {}).kind) config.load = { kind };
    for (const input of form.querySelectorAll(".field input, .field select")) {
      if (input.name === "load.kind") continue;
      const group = input.closest("[data-load-kind]");
      if (group && group.dataset.loadKind !== kind) continue;
      const changedKind = group && kind !== (stored.load || {}).kind;
      if (input.dataset.dirty !== "true" && !changedKind) continue;
      setPath(config, input.name, inputValue(form, input));
    }
    return config;
  }

  function showLoadKind(form) {
    const select = form.querySelector('[name="load.kind"]');
    if (!select) return;
    for (const group of form.querySelectorAll("[data-load-kind]")) group.hidden = group.dataset.loadKind !== select.value;
  }

  /** Wire the editor of well `wellId`; `onSaved(well)` runs after a successful save. */
  function init(form, wellId, onSaved) {
    const formMessage = document.getElementById("form-message");
    let stored = null;
    BDS.api(`wells/${wellId}`).then((well) => { stored = well.config; })
      .catch((err) => BDS.showMessage(formMessage, `could not load the well: ${BDS.problemText(err)}`));
    for (const radio of form.querySelectorAll('input[name="units"]')) radio.addEventListener("change", () => applyUnits(form));
    form.addEventListener("input", (event) => {
      const input = event.target;
      if (!input.name || input.name === "units") return;
      input.dataset.dirty = "true";
      checkInput(form, input);
    });
    form.addEventListener("change", (event) => {
      if (event.target.name === "load.kind") showLoadKind(form);
      else if (event.target.tagName === "SELECT") event.target.dataset.dirty = "true";
    });
    form.addEventListener("submit", async (event) => {
      event.preventDefault();
      clearMessages(form);
      const inputs = [...form.querySelectorAll(".field input[data-kind]")].filter((i) => i.dataset.dirty === "true");
      if (!inputs.every((i) => checkInput(form, i))) {
        BDS.showMessage(formMessage, "fix the marked fields first");
        return;
      }
      if (!stored) return;
      BDS.showMessage(formMessage, "saving…", "muted");
      try {
        const well = await BDS.api(`wells/${wellId}`, { method: "PUT", json: edited(form, stored) });
        stored = well.config;
        for (const input of form.querySelectorAll("[data-dirty]")) delete input.dataset.dirty;
        BDS.showMessage(formMessage, `saved as version ${well.version}`, "ok");
        onSaved(well);
      } catch (err) {
        if (err instanceof BDS.ApiError && err.problem.errors) showErrors(form, err.problem, formMessage);
        else BDS.showMessage(formMessage, `not saved: ${BDS.problemText(err)}`);
      }
    });
    showLoadKind(form);
    applyUnits(form);
  }

  window.BDS.editor = { init, applyUnits };
})();
