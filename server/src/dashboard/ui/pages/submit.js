// Submit a campaign: trial, preset, design, factors with their ranges, fixed parameters (or a
// staged campaign's optimum), target. The server checks every field; a refusal (422) is shown
// beside each field it names.

import * as api from '../api.js';
import { h, fill } from '../dom.js';
import { shortId } from '../format.js';
import { notice, section } from '../widgets.js';

/** The paper's factors and targets (Tables 1 and 2), offered until the user changes them. */
const PAPER = {
  repose: {
    target: 35.5,
    factors: [
      ['soil_soil.surface_energy', 0.1, 0.3],
      ['soil_soil.static_friction', 0.32, 1.0],
      ['soil_soil.rolling_friction', 0.01, 0.3],
      ['soil_soil.restitution', 0.1, 0.5],
    ],
  },
  slide: {
    target: 31.5,
    factors: [
      ['soil_steel.static_friction', 0.1, 0.6],
      ['soil_steel.rolling_friction', 0.02, 0.4],
      ['soil_steel.restitution', 0.1, 0.5],
    ],
  },
  field: { target: null, factors: [] },
};

function field(name, control, hint) {
  return h('div', { class: 'field', 'data-field': name }, control, hint ? h('div', { class: 'hint' }, hint) : null, h('div', { class: 'field-error' }));
}

function labelled(text, name, control, hint) {
  const id = `f-${name.replace(/[^\w]/g, '-')}`;
  control.id = id;
  return h('div', { class: 'form-row' }, h('label', { for: id }, text), field(name, control, hint));
}

const number = (props) => h('input', { type: 'number', step: 'any', inputmode: 'decimal', ...props });

export async function render(view, _params, ctx) {
  document.title = 'New campaign · demcal';
  if (!ctx.session.canSubmit) {
    fill(view, h('h1', {}, 'New campaign'), notice('info', 'Submitting needs a submit or admin token. ', h('a', { href: '#/login?next=/submit' }, 'Log in.')));
    return;
  }
  const catalog = await api.get('/catalog');
  const campaigns = await api.get('/campaigns');
  const copy = ctx.query.get('copy');
  const stageOf = ctx.query.get('stage_of');
  const base = copy ? (await api.get(`/campaigns/${copy}`)).spec : null;
  const params = catalog.parameters;
  const paramOptions = (selected) => params.map((p) => h('option', { value: p.name, selected: p.name === selected }, `${p.label}${p.unit ? ` (${p.unit})` : ''}`));
  const paramInfo = (name) => params.find((p) => p.name === name);

  const errors = h('div', { class: 'form-errors', id: 'form-errors' });
  const name = h('input', { type: 'text', name: 'name', maxlength: 200, placeholder: 'soil–soil repose, Box–Behnken', value: base ? `${base.name} (copy)` : '' });
  const trial = h('select', { name: 'trial' }, catalog.trials.map((t) => h('option', { value: t.name }, `${t.name} — ${t.response}`)));
  const presetHint = h('span');
  const preset = h('select', { name: 'preset' }, catalog.presets.map((p) => h('option', { value: p.name }, p.name)));
  const kind = h('select', { name: 'design.kind' }, catalog.designs.map((d) => h('option', { value: d.kind }, d.label)));
  const center = number({ name: 'design.center_points', min: 0, max: catalog.limits.max_center_points, step: 1, placeholder: 'default' });
  const variant = h('select', { name: 'design.variant' }, ['face_centred', 'circumscribed', 'inscribed'].map((v) => h('option', { value: v }, v.replace('_', '-'))));
  const half = h('input', { type: 'checkbox', name: 'design.half_fraction' });
  const seeds = number({ name: 'design.seeds', min: 1, max: catalog.limits.max_verification_seeds, step: 1, value: 3 });
  const replicates = number({ name: 'replicates', min: 1, max: catalog.limits.max_replicates, step: 1, value: 1 });
  const seed = number({ name: 'seed', min: 0, step: 1, value: 1 });
  const target = number({ name: 'targets[0].value', placeholder: 'measured value' });
  const spread = number({ name: 'targets[0].spread', min: 0, placeholder: 'optional' });
  const factorRows = h('tbody');
  const fixedRows = h('tbody');
  const staged = h('input', { type: 'checkbox', name: 'staged' });
  const parent = h('select', { name: 'fixed_from.campaign' }, campaigns.filter((c) => c.spec.design.kind !== 'verification').map((c) => h('option', { value: c.id }, `${c.name} (${shortId(c.id)})`)));
  const rank = number({ name: 'fixed_from.rank', min: 1, step: 1, placeholder: 'the chosen solution' });
  let touched = Boolean(base);

  function factorRow(fname, low, high) {
    const tr = h('tr', { class: 'factor-row' });
    const sel = h('select', { 'data-role': 'name' }, paramOptions(fname));
    const lo = number({ 'data-role': 'low', value: low ?? '' });
    const hi = number({ 'data-role': 'high', value: high ?? '' });
    const unit = h('td', { class: 'muted' });
    const info = () => {
      const p = paramInfo(sel.value);
      fill(unit, p ? `${p.unit || '—'} · default ${p.default}` : '');
    };
    sel.addEventListener('change', info);
    info();
    const remove = h('button', { type: 'button', class: 'small', title: 'Remove this factor', 'data-action': 'remove-factor' }, 'Remove');
    remove.addEventListener('click', () => {
      tr.remove();
      renumber();
    });
    for (const el of [sel, lo, hi]) el.addEventListener('input', () => (touched = true));
    tr.append(h('td', { class: 'letter' }), h('td', {}, field('', sel)), h('td', {}, field('', lo)), h('td', {}, field('', hi)), unit, h('td', {}, remove));
    factorRows.append(tr);
    renumber();
  }

  function renumber() {
    [...factorRows.children].forEach((tr, i) => {
      tr.querySelector('.letter').textContent = String.fromCharCode(65 + i);
      const [n, lo, hi] = tr.querySelectorAll('.field');
      n.dataset.field = `factors[${i}].name`;
      lo.dataset.field = `factors[${i}].low`;
      hi.dataset.field = `factors[${i}].high`;
      n.querySelector('select').setAttribute('name', `factors[${i}].name`);
      lo.querySelector('input').setAttribute('name', `factors[${i}].low`);
      hi.querySelector('input').setAttribute('name', `factors[${i}].high`);
    });
  }

  function fixedRow(fname, value) {
    const tr = h('tr', { class: 'fixed-row' });
    const sel = h('select', { 'data-role': 'name' }, paramOptions(fname));
    const val = number({ 'data-role': 'value', value: value ?? '' });
    const wrap = field(`fixed.${sel.value}`, val);
    const unit = h('td', { class: 'muted' });
    const info = () => {
      const p = paramInfo(sel.value);
      wrap.dataset.field = `fixed.${sel.value}`;
      val.setAttribute('name', `fixed.${sel.value}`);
      fill(unit, p ? `${p.unit || '—'} · default ${p.default}` : '');
    };
    sel.addEventListener('change', info);
    info();
    const remove = h('button', { type: 'button', class: 'small', 'data-action': 'remove-fixed' }, 'Remove');
    remove.addEventListener('click', () => tr.remove());
    tr.append(h('td', {}, sel), h('td', {}, wrap), unit, h('td', {}, remove));
    fixedRows.append(tr);
  }

  function loadPaper() {
    const p = PAPER[trial.value] || PAPER.field;
    factorRows.replaceChildren();
    for (const [n, lo, hi] of p.factors) factorRow(n, lo, hi);
    target.value = p.target ?? '';
  }

  function showDesign() {
    const k = kind.value;
    for (const el of view.querySelectorAll('[data-for-design]')) el.hidden = !el.dataset.forDesign.split(' ').includes(k);
  }

  const presetInfo = () => fill(presetHint, (catalog.presets.find((p) => p.name === preset.value) || {}).description || '');
  preset.addEventListener('change', presetInfo);
  kind.addEventListener('change', showDesign);
  trial.addEventListener('change', () => {
    if (!touched) loadPaper();
  });
  const parentRow = h('div', { class: 'form-row', 'data-for-staged': '' }, h('label', { for: 'f-parent' }, 'Optimum of'), field('fixed_from.campaign', parent), h('label', { for: 'f-rank' }, 'Solution rank'), field('fixed_from.rank', rank));
  parent.id = 'f-parent';
  rank.id = 'f-rank';
  const showStaged = () => (parentRow.hidden = !staged.checked);
  staged.addEventListener('change', showStaged);

  // Start from a copied spec, or from the paper's first stage.
  if (base) {
    trial.value = base.trial;
    preset.value = base.preset;
    if (base.design.kind === 'points') {
      // Explicit points are not made in this form, but a copy keeps them.
      kind.append(h('option', { value: 'points' }, `Explicit points (the copied campaign's ${base.design.points.length})`));
    }
    kind.value = base.design.kind;
    if (base.design.center_points !== undefined && base.design.center_points !== null) center.value = base.design.center_points;
    if (base.design.variant) variant.value = base.design.variant;
    half.checked = Boolean(base.design.half_fraction);
    if (base.design.seeds) seeds.value = base.design.seeds;
    replicates.value = base.replicates;
    seed.value = base.seed;
    for (const f of base.factors) factorRow(f.name, f.low, f.high);
    for (const [k, v] of Object.entries(base.fixed)) fixedRow(k, v);
    if (base.targets[0]) {
      target.value = base.targets[0].value;
      if (base.targets[0].spread !== null && base.targets[0].spread !== undefined) spread.value = base.targets[0].spread;
    }
    if (base.fixed_from) {
      staged.checked = true;
      parent.value = base.fixed_from.campaign;
      if (base.fixed_from.rank) rank.value = base.fixed_from.rank;
    }
  } else {
    preset.value = 'quick';
    loadPaper();
  }
  if (stageOf) {
    staged.checked = true;
    parent.value = stageOf;
    const from = campaigns.find((c) => c.id === stageOf);
    if (from && from.spec.trial === 'repose' && !base) {
      trial.value = 'slide';
      loadPaper();
    }
  }

  const submitButton = h('button', { type: 'submit', class: 'primary', id: 'submit-campaign' }, 'Submit campaign');
  const form = h('form', { id: 'submit-form', class: 'form', novalidate: true },
    h('nav', { class: 'crumbs' }, h('a', { href: '#/campaigns' }, 'Campaigns'), ' › new'),
    h('h1', {}, 'New campaign'),
    errors,
    section('Campaign',
      labelled('Name', 'name', name),
      labelled('Trial', 'trial', trial),
      labelled('Preset', 'preset', preset, presetHint)),
    section('Design',
      labelled('Design', 'design', kind),
      h('div', { 'data-for-design': 'box_behnken central_composite factorial' }, labelled('Centre points', 'design.center_points', center, 'blank: the design\'s usual number')),
      h('div', { 'data-for-design': 'central_composite' }, labelled('Variant', 'design.variant', variant), labelled('Half fraction', 'design.half_fraction', half)),
      h('div', { 'data-for-design': 'verification' }, labelled('Seeds', 'design.seeds', seeds, 'replicate runs of the fixed set, each with its own seed')),
      labelled('Replicates', 'replicates', replicates, 'runs per design point'),
      labelled('Seed', 'seed', seed, 'run k uses seed + k; the same seed gives the same run order')),
    h('div', { 'data-for-design': 'box_behnken central_composite factorial points' },
      section('Factors',
        field('factors', h('span')),
        h('table', { class: 'table compact form-table', id: 'factors' },
          h('thead', {}, h('tr', {}, h('th'), h('th', {}, 'Parameter'), h('th', {}, 'Low (−1)'), h('th', {}, 'High (+1)'), h('th', {}, 'Unit'), h('th'))),
          factorRows),
        h('div', { class: 'actions' },
          h('button', { type: 'button', id: 'add-factor', onclick: () => { touched = true; factorRow(params[0].name, '', ''); } }, 'Add factor'),
          h('button', { type: 'button', class: 'link', onclick: () => { touched = false; loadPaper(); } }, 'The paper\'s factors for this trial')))),
    section('Fixed parameters',
      h('p', { class: 'hint' }, 'Parameters held at a value in every run; the rest keep the paper\'s calibrated set.'),
      field('fixed', h('span')),
      h('table', { class: 'table compact form-table', id: 'fixed' }, h('thead', {}, h('tr', {}, h('th', {}, 'Parameter'), h('th', {}, 'Value'), h('th', {}, 'Unit'), h('th'))), fixedRows),
      h('div', { class: 'actions' }, h('button', { type: 'button', onclick: () => fixedRow(params[0].name, '') }, 'Add fixed parameter')),
      h('div', { class: 'form-row' }, h('label', { for: 'f-staged' }, 'Staged'), h('div', { class: 'field' }, h('label', { class: 'check' }, staged, ' take the fixed parameters from another campaign\'s optimum'))),
      parentRow),
    section('Target',
      field('targets', h('span')),
      h('div', { class: 'form-row' }, h('label', { for: 'f-target' }, 'Measured value'), field('targets[0].value', target), h('label', { for: 'f-spread' }, '± sd'), field('targets[0].spread', spread))),
    h('div', { class: 'actions sticky' }, submitButton, h('a', { href: '#/campaigns', class: 'button' }, 'Cancel')));
  staged.id = 'f-staged';
  target.id = 'f-target';
  spread.id = 'f-spread';
  fill(view, form);
  presetInfo();
  showDesign();
  showStaged();

  const clearErrors = () => {
    fill(errors);
    for (const el of form.querySelectorAll('.field.invalid')) el.classList.remove('invalid');
    for (const el of form.querySelectorAll('.field-error')) fill(el);
  };

  /** Shows a message beside the field it names, or the nearest enclosing one; false if none. */
  const mark = (path, reason) => {
    let p = path;
    while (p) {
      const el = form.querySelector(`.field[data-field="${CSS.escape(p)}"]`);
      if (el && !el.closest('[hidden]')) {
        el.classList.add('invalid');
        const msg = el.querySelector('.field-error');
        msg.append(h('div', {}, p === path ? reason : `${path}: ${reason}`));
        return true;
      }
      const cut = Math.max(p.lastIndexOf('.'), p.lastIndexOf('['));
      p = cut > 0 ? p.slice(0, cut) : '';
    }
    return false;
  };

  const num = (el, path, bad, required) => {
    if (el.value.trim() === '') {
      if (required) bad.push([path, 'enter a number']);
      return undefined;
    }
    const v = Number(el.value);
    if (!Number.isFinite(v) || el.validity.badInput) {
      bad.push([path, 'not a number']);
      return undefined;
    }
    return v;
  };

  const spec = () => {
    const bad = [];
    const k = kind.value;
    const designSpec = { kind: k };
    if (k === 'verification') designSpec.seeds = num(seeds, 'design.seeds', bad, true);
    else if (k === 'points') designSpec.points = base.design.points;
    else {
      const c = num(center, 'design.center_points', bad, false);
      if (c !== undefined) designSpec.center_points = c;
      if (k === 'central_composite') {
        designSpec.variant = variant.value;
        designSpec.half_fraction = half.checked;
      }
    }
    const factors = k === 'verification' ? [] : [...factorRows.children].map((tr, i) => ({
      name: tr.querySelector('[data-role=name]').value,
      low: num(tr.querySelector('[data-role=low]'), `factors[${i}].low`, bad, true),
      high: num(tr.querySelector('[data-role=high]'), `factors[${i}].high`, bad, true),
    }));
    const fixed = {};
    for (const tr of fixedRows.children) {
      const n = tr.querySelector('[data-role=name]').value;
      const v = num(tr.querySelector('[data-role=value]'), `fixed.${n}`, bad, true);
      if (n in fixed) bad.push([`fixed.${n}`, 'fixed twice']);
      fixed[n] = v;
    }
    const t = num(target, 'targets[0].value', bad, false);
    const sp = num(spread, 'targets[0].spread', bad, false);
    if (t === undefined && sp !== undefined) bad.push(['targets[0].value', 'a spread needs a value']);
    const out = {
      name: name.value,
      trial: trial.value,
      preset: preset.value,
      fixed,
      factors,
      design: designSpec,
      replicates: num(replicates, 'replicates', bad, true),
      seed: num(seed, 'seed', bad, true),
      targets: t === undefined ? [] : [sp === undefined ? { value: t } : { value: t, spread: sp }],
    };
    if (staged.checked) {
      out.fixed_from = { campaign: parent.value };
      const r = num(rank, 'fixed_from.rank', bad, false);
      if (r !== undefined) out.fixed_from.rank = r;
    }
    return [out, bad];
  };

  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    clearErrors();
    const [body, bad] = spec();
    if (bad.length) {
      for (const [p, r] of bad) mark(p, r);
      fill(errors, notice('error', `${bad.length} field${bad.length === 1 ? '' : 's'} to correct before submitting.`));
      return;
    }
    submitButton.disabled = true;
    fill(submitButton, 'Submitting…');
    try {
      const created = await api.post('/campaigns', body);
      ctx.navigate(`#/campaigns/${created.id}`);
    } catch (err) {
      submitButton.disabled = false;
      fill(submitButton, 'Submit campaign');
      if (err instanceof api.ApiError && err.status === 422) {
        const loose = err.fields.filter((f) => !mark(f.field, f.reason));
        fill(errors, notice('error',
          h('strong', {}, `The server refused ${err.fields.length} field${err.fields.length === 1 ? '' : 's'}`), ' (shown beside each).',
          loose.length ? h('ul', {}, loose.map((f) => h('li', {}, h('code', {}, f.field), `: ${f.reason}`))) : null));
        const first = form.querySelector('.field.invalid');
        if (first) first.scrollIntoView({ block: 'center' });
      } else {
        fill(errors, notice('error', `Not submitted: ${err.message}`));
      }
    }
  });
}
