// The #lights fieldset <-> state.lighting. The controls take the URL's syntax: a number, or
// r,g,b; intensity, specular, hardness and the position are greyed while the light is off.

import { $, state } from './page.js';
import { applyLightParameter, defaultLighting, formatLightVector } from './lighting-params.js';

const LIGHT_CONTROLS = { intensity: 'intensity', specular: 'specular', hardness: 'hardness', ambient: 'ambient', env_strength: 'env-strength' };
const POSITION_CONTROLS = ['light-x', 'light-y', 'light-z'];

// Every control of the #lights fieldset, for the page's input listener.
export const LIGHT_CONTROL_IDS = ['point-light', ...POSITION_CONTROLS, ...Object.values(LIGHT_CONTROLS)];

export function showLightControls(l) {
  $('point-light').checked = l.pointLight;
  POSITION_CONTROLS.forEach((id, i) => { $(id).value = String(l.position[i]); });
  $('intensity').value = formatLightVector(l.intensity);
  $('specular').value = formatLightVector(l.specular);
  $('hardness').value = String(l.hardness);
  $('ambient').value = formatLightVector(l.ambient);
  $('env-strength').value = String(l.envStrength);
  enableLightControls(l.pointLight);
}

export function enableLightControls(pointLight) {
  for (const id of [...POSITION_CONTROLS, 'intensity', 'specular', 'hardness']) $(id).disabled = !pointLight;
  $('lights').classList.toggle('light-off', !pointLight);
}

// The lights the controls hold, each control checked as the server checks its parameter: a
// refused value marks its control (aria-invalid) and adds its message to `errors`.
export function lightingFromControls() {
  const l = { ...defaultLighting(), position: state.lighting.position };
  const errors = [];
  const apply = (key, value, ids) => {
    try {
      applyLightParameter(key, value, l);
      for (const id of ids) { $(id).setCustomValidity(''); $(id).removeAttribute('aria-invalid'); }
    } catch (e) {
      errors.push(e.message);
      for (const id of ids) { $(id).setCustomValidity(e.message); $(id).setAttribute('aria-invalid', 'true'); }
    }
  };
  const on = $('point-light').checked;
  if (on) apply('light', POSITION_CONTROLS.map((id) => $(id).value.trim()).join(','), POSITION_CONTROLS);
  for (const key of on ? ['intensity', 'specular', 'hardness'] : []) apply(key, $(LIGHT_CONTROLS[key]).value.trim(), [LIGHT_CONTROLS[key]]);
  if (!on) {  // kept for when the light is turned on again, not read meanwhile
    for (const key of ['intensity', 'specular', 'hardness']) l[key] = state.lighting[key];
    for (const id of [...POSITION_CONTROLS, 'intensity', 'specular', 'hardness']) { $(id).setCustomValidity(''); $(id).removeAttribute('aria-invalid'); }
  }
  apply('ambient', $('ambient').value.trim(), ['ambient']);
  apply('env_strength', $('env-strength').value.trim(), ['env-strength']);
  return { lighting: l, errors };
}
