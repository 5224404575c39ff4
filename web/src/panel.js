// The side panel: mesh line, the pending cut (time, isoline slider, buttons), the parts
// list (colour, name, show/hide, export, delete), undo/redo.
import { partColor } from './viewer.js';

const $ = (id) => document.getElementById(id);

export class Panel {
  constructor(actions) {
    this.actions = actions;
    $('accept').onclick = () => actions.accept();
    $('discard').onclick = () => actions.discard();
    $('flip').onclick = () => actions.flip();
    $('undo').onclick = () => actions.undo();
    $('redo').onclick = () => actions.redo();
    $('clear').onclick = () => actions.clear();
    $('export-obj').onclick = () => actions.exportAll('obj');
    $('export-ply').onclick = () => actions.exportAll('ply');
    const slider = $('isoline');
    slider.oninput = () => { $('isoline-value').textContent = slider.value; };
    slider.onchange = () => actions.isoline(Number(slider.value));
    this.rtt = null;
  }

  roundTrip(ms) { this.rtt = ms; }

  update(state) {
    const m = state.mesh;
    $('mesh-info').textContent = `${m.name}: ${m.vertices.toLocaleString()} vertices, ` +
      `${m.triangles.toLocaleString()} triangles · precompute ${Math.round(m.precompute_ms)} ms` +
      (state.autosave_error ? ` · NOT SAVED: ${state.autosave_error}` : '');
    $('undo').disabled = !state.can_undo;
    $('redo').disabled = !state.can_redo;
    const p = state.pending;
    $('pending').hidden = !p;
    if (p) {
      const t = p.timings_ms;
      const percent = (100 * p.area / p.segment_area).toFixed(1);
      $('pending-info').innerHTML = '';
      const lines = [
        `cut in <b>${t.total.toFixed(1)} ms</b>` + (this.rtt ? ` (${Math.round(this.rtt)} ms to the screen)` : ''),
        `sampling ${t.sampling.toFixed(1)} · field ${t.field.toFixed(1)} · isolines ${t.isolines.toFixed(1)}` +
          (t.refine > 0 ? ` · refine ${t.refine.toFixed(1)}` : '') +
          (t.factor > 0 ? ` · factorization ${t.factor.toFixed(0)}` : ''),
        `${p.spec.strokes.length} stroke${p.spec.strokes.length > 1 ? 's' : ''}, ${p.pairs_used} pairs · ` +
          `part ${p.triangles} triangles, ${percent}% of the segment${p.flip ? ' (flipped)' : ''}`,
      ];
      for (const html of lines) { const d = document.createElement('div'); d.innerHTML = html; $('pending-info').append(d); }
      const slider = $('isoline');
      slider.max = String(p.isolines.length);
      slider.value = String(p.chosen);
      const valid = p.isolines.filter((c) => c.valid).length;
      const naive = p.field === 'naive';
      $('isoline-value').textContent =
        `${p.chosen} of ${p.isolines.length} (${valid} usable) of the ${naive ? 'naive' : 'averaged'} field` +
        (p.refined ? ', moved onto the creases' : '');
      $('isoline-value').title = naive
        ? 'the naive field (every T_f fixed to 1, every T_b to 0) scored clearly higher than the averaged field here'
        : 'the averaged field of the stroke\'s pairs (the paper\'s)';
    }
    const list = $('parts');
    list.innerHTML = '';
    for (const part of state.parts) {
      const li = document.createElement('li');
      li.dataset.label = part.label;
      if (!part.visible) li.classList.add('hidden-part');
      const swatch = document.createElement('span');
      swatch.className = 'swatch';
      swatch.style.background = partColor(part.label);
      const eye = document.createElement('input');
      eye.type = 'checkbox';
      eye.checked = part.visible;
      eye.title = 'show / hide';
      eye.className = 'visible';
      eye.onchange = () => this.actions.setVisible(part.label, eye.checked);
      const name = document.createElement('input');
      name.type = 'text';
      name.value = part.name;
      name.className = 'name';
      name.onchange = () => this.actions.rename(part.label, name.value);
      name.onkeydown = (e) => { if (e.key === 'Enter') name.blur(); };
      const faces = document.createElement('span');
      faces.className = 'faces';
      faces.textContent = `${part.faces.toLocaleString()} f`;
      faces.title = `${part.faces} input faces, ${part.export_triangles} triangles when exported`;
      const obj = document.createElement('button');
      obj.textContent = '⤓';
      obj.title = 'export this part (.obj)';
      obj.className = 'export';
      obj.onclick = () => this.actions.exportPart(part.label, 'obj');
      li.append(swatch, eye, name, faces, obj);
      if (part.label > 0) {
        const del = document.createElement('button');
        del.textContent = '×';
        del.title = 'delete: the part goes back to the one it was cut from';
        del.className = 'delete';
        del.onclick = () => this.actions.remove(part.label);
        li.append(del);
      }
      list.append(li);
    }
  }
}
