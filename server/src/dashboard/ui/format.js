// Numbers, times and names as the pages show them. Statistics follow Design-Expert's print
// format (the rsm crate's `format::de`): two decimals from 1 up, four below, p < 0.0001 as such.

export function de(x) {
  if (x === null || x === undefined) return '';
  if (!Number.isFinite(x)) return 'N/A';
  const a = Math.abs(x);
  if (a >= 1) {
    const s = (Math.round(a * 100 + 1e-7) / 100).toFixed(2);
    const [int, frac] = s.split('.');
    const grouped = int.replace(/\B(?=(\d{3})+(?!\d))/g, ',');
    return `${x < 0 ? '-' : ''}${grouped}.${frac}`;
  }
  const s = (Math.round(x * 1e4 + (x >= 0 ? 1e-7 : -1e-7)) / 1e4).toFixed(4);
  return s === '-0.0000' ? '0.0000' : s;
}

export function pValue(p) {
  if (p === null || p === undefined) return '';
  return p < 1e-4 ? '< 0.0001' : p.toFixed(4);
}

/** `x` to `digits` significant digits, plain between 1e-4 and 1e7. */
export function sig(x, digits = 4) {
  if (x === null || x === undefined) return '';
  if (!Number.isFinite(x)) return String(x);
  if (x === 0) return '0';
  const a = Math.abs(x);
  if (a < 1e-4 || a >= 1e7) return x.toExponential(digits - 1);
  const s = x.toPrecision(digits);
  return s.includes('e') ? String(Number(s)) : s.replace(/(\.\d*?)0+$/, '$1').replace(/\.$/, '');
}

/** A response value (angle or displacement): two decimals. */
export function resp(x) {
  return x === null || x === undefined || !Number.isFinite(x) ? '' : x.toFixed(2);
}

export function pct(f) {
  return `${Math.round(100 * f)} %`;
}

/** Seconds as "8.4 s", "3 min 05 s", "2 h 10 min". */
export function duration(sec) {
  if (sec === null || sec === undefined || !Number.isFinite(sec)) return '';
  if (sec < 0) sec = 0;
  if (sec < 60) return `${sec < 10 ? sec.toFixed(1) : Math.round(sec)} s`;
  const m = Math.floor(sec / 60);
  if (m < 60) return `${m} min ${String(Math.round(sec - 60 * m)).padStart(2, '0')} s`;
  const h = Math.floor(m / 60);
  if (h < 48) return `${h} h ${String(m - 60 * h).padStart(2, '0')} min`;
  return `${Math.round(h / 24)} d`;
}

export function now() {
  return Date.now() / 1000;
}

/** A Unix time as "12 s ago". */
export function ago(t) {
  if (!t) return '';
  const d = now() - t;
  if (d < 2) return 'just now';
  return `${duration(d)} ago`;
}

export function dateTime(t) {
  if (!t) return '';
  const d = new Date(t * 1000);
  const pad = (n) => String(n).padStart(2, '0');
  return `${d.getFullYear()}-${pad(d.getMonth() + 1)}-${pad(d.getDate())} ${pad(d.getHours())}:${pad(d.getMinutes())}:${pad(d.getSeconds())}`;
}

export function shortId(id) {
  return id ? id.slice(-8) : '';
}

const UNITS = { surface_energy: 'J/m²', density: 'kg/m³', shear_modulus: 'Pa' };

/** A parameter's unit from its name (empty for dimensionless). */
export function unit(name) {
  return UNITS[String(name).split('.').pop()] || '';
}

/** `soil_steel.rolling_friction` → `soil–steel rolling friction`. */
export function label(name) {
  const [group, field] = String(name).includes('.') ? name.split('.') : ['', name];
  return `${group.replaceAll('_', '–')} ${field.replaceAll('_', ' ')}`.trim();
}

/** A parameter with its unit: `soil–soil surface energy (J/m²)`. */
export function labelUnit(name) {
  const u = unit(name);
  return u ? `${label(name)} (${u})` : label(name);
}

const RESPONSE = { repose: ['repose angle', '°'], slide: ['sliding angle', '°'], field: ['deep-layer displacement', 'mm'] };

/** The response of a trial: [name, unit]. */
export function response(trial) {
  return RESPONSE[trial] || ['response', ''];
}

const DESIGNS = {
  box_behnken: 'Box–Behnken',
  central_composite: 'Central composite',
  factorial: 'Three-level factorial',
  points: 'Explicit points',
  verification: 'Verification',
};

/** A design spec in words: "Box–Behnken, 2 centre points". */
export function design(d) {
  if (!d) return '';
  const parts = [DESIGNS[d.kind] || d.kind];
  if (d.kind === 'central_composite') parts.push((d.variant || 'face_centred').replace('_', '-'));
  if (d.half_fraction) parts.push('half fraction');
  if (d.center_points !== undefined && d.center_points !== null) parts.push(`${d.center_points} centre points`);
  if (d.kind === 'verification') parts.push(`${d.seeds} seeds`);
  if (d.kind === 'points') parts.push(`${d.points.length} points`);
  return parts.join(', ');
}
