// Shared helpers of the dashboard pages: API calls, formatting, inline SVG plots with hover.
const API = '/api/v1';

async function api(path, options = {}) {
  const token = localStorage.getItem('rheolab-token');
  const headers = Object.assign({ 'Content-Type': 'application/json' }, options.headers || {});
  if (token && options.method === 'POST') headers.Authorization = 'Bearer ' + token;
  const response = await fetch(API + path, Object.assign({}, options, { headers }));
  const text = await response.text();
  let body = null;
  try { body = JSON.parse(text); } catch (e) { body = text; }
  if (!response.ok) {
    const message = body && body.detail ? body.detail : response.status + ' ' + text;
    throw Object.assign(new Error(message), { problem: body, status: response.status });
  }
  return body;
}

// The detail of a problem+json answer, or the answer's text.
function problemText(text) {
  try { return JSON.parse(text).detail || text; } catch (e) { return text; }
}

function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') node.className = v; else if (k === 'text') node.textContent = v; else node.setAttribute(k, v);
  }
  for (const c of children) node.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return node;
}

function fmt(v, digits = 4) {
  if (v === null || v === undefined || Number.isNaN(v)) return '–';
  if (typeof v !== 'number') return String(v);
  if (v === 0) return '0';
  const a = Math.abs(v);
  return a >= 1e-2 && a < 1e5 ? String(Number(v.toPrecision(digits))) : v.toExponential(digits - 1);
}

function seconds(s) {
  if (s === null || s === undefined) return '–';
  if (s < 90) return s.toFixed(1) + ' s';
  if (s < 5400) return (s / 60).toFixed(1) + ' min';
  return (s / 3600).toFixed(1) + ' h';
}

function bar(fraction) {
  const outer = el('span', { class: 'bar', title: (100 * fraction).toFixed(0) + ' %' });
  outer.append(el('span', { style: 'width:' + (100 * fraction).toFixed(1) + '%' }));
  return outer;
}

function stateTag(state) { return el('span', { class: 'state ' + state, text: state }); }

function param(name) { return new URLSearchParams(location.search).get(name); }

// Loads an SVG figure into a box; points show their run on hover and open it on click.
async function plot(box, path) {
  const response = await fetch(API + path);
  const text = await response.text();
  // The figure is SVG drawn by this server; an error's text is shown as text, never parsed.
  if (response.ok) box.innerHTML = text;
  else box.replaceChildren(el('p', { class: 'bad', text: problemText(text) }));
  box.classList.add('plot-box');
  const hover = document.getElementById('hover');
  for (const point of box.querySelectorAll('circle.point')) {
    const title = point.querySelector('title');
    if (!title || !hover) continue;
    point.addEventListener('mouseenter', (e) => {
      hover.textContent = title.textContent;
      hover.style.display = 'block';
      hover.style.left = e.clientX + 12 + 'px';
      hover.style.top = e.clientY + 12 + 'px';
    });
    point.addEventListener('mouseleave', () => { hover.style.display = 'none'; });
  }
}

// A CSV download of an HTML table, made in the page.
function csvButton(table, name) {
  const button = el('button', { type: 'button', text: 'Download CSV' });
  button.addEventListener('click', () => {
    const rows = [...table.querySelectorAll('tr')].map((tr) =>
      [...tr.children].map((c) => '"' + c.textContent.replace(/"/g, '""') + '"').join(','));
    const link = el('a', { href: 'data:text/csv;charset=utf-8,' + encodeURIComponent(rows.join('\n')), download: name });
    document.body.append(link);
    link.click();
    link.remove();
  });
  return button;
}

function header() {
  document.body.prepend(el('header', {},
    el('a', { class: 'brand', href: '/' }, 'rheolab'),
    el('a', { href: '/' }, 'Runs and sweeps'),
    el('a', { href: '/new.html' }, 'New sweep'),
    el('a', { href: '/calibrate.html' }, 'Calibrations'),
    el('a', { href: '/paper.html' }, 'The paper'),
    el('a', { href: '/doc.html?page=README.md' }, 'Docs')));
  document.body.append(el('div', { id: 'hover' }));
}

// The paper case (from `/paper`) a spec hash belongs to, with a link to its first row of
// docs/paper.md on the paper page; an empty text when it is none.
async function paperLink(specHash) {
  if (!specHash) return '';
  const catalogue = await api('/paper');
  const c = catalogue.cases.find((k) => k.spec_hashes.includes(specHash));
  if (!c) return '';
  const rows = catalogue.rows.filter((r) => c.rows.includes(r.anchor));
  return el('span', { class: 'paper-case' }, 'paper case ', el('code', {}, 'cases/paper/' + c.name + '.json'), ': ',
    ...rows.flatMap((r, k) => [k ? ', ' : '', el('a', { href: '/paper.html#' + r.anchor }, r.figure)]),
    ' (its row of ' + catalogue.doc + ')');
}

// Markdown of the docs pages, inline: code spans as code, *emphasis* and **strong**, links as
// links. `page` is the file of docs/ the text is from, against which a link's target is read:
// a page of docs/ (`model.md#eq-17-α-as-a-viscosity`, `#anchor` for `page` itself) opens on
// the dashboard's doc page at its anchor; a file elsewhere in the repository
// (`../src/model/soft.rs`), which the dashboard does not serve, shows its repository path
// as text beside the link's text; a URL stays a URL.
function markdownInline(text, page = 'paper.md') {
  const out = [];
  let plain = '';
  const flush = () => { if (plain) out.push(plain); plain = ''; };
  let i = 0;
  while (i < text.length) {
    const c = text[i];
    if (c === '`') {
      const end = text.indexOf('`', i + 1);
      if (end > i) { flush(); out.push(el('code', {}, text.slice(i + 1, end))); i = end + 1; continue; }
    }
    if (c === '[') {
      const link = markdownLink(text, i);
      if (link) { flush(); out.push(docLink(link.label, link.target, page)); i = link.end; continue; }
    }
    if (c === '*' && (i === 0 || /[\s(]/.test(text[i - 1]))) {
      const strong = text.startsWith('**', i);
      const mark = strong ? '**' : '*';
      const end = text.indexOf(mark, i + mark.length);
      if (end > i + mark.length && !/\s/.test(text[i + mark.length]) && !/\w/.test(text[end + mark.length] || '')) {
        flush();
        out.push(el(strong ? 'strong' : 'em', {}, ...markdownInline(text.slice(i + mark.length, end), page)));
        i = end + mark.length;
        continue;
      }
    }
    plain += c;
    i += 1;
  }
  flush();
  return out;
}

// The link `[label](target)` starting at `text[at]`, or null: the label may hold brackets and
// code spans, the target parentheses (balanced).
function markdownLink(text, at) {
  let depth = 0;
  let i = at;
  for (; i < text.length; i += 1) {
    if (text[i] === '`') { const end = text.indexOf('`', i + 1); if (end < 0) return null; i = end; continue; }
    if (text[i] === '[') depth += 1;
    if (text[i] === ']' && --depth === 0) break;
  }
  if (i >= text.length || text[i + 1] !== '(') return null;
  let parens = 0;
  for (let j = i + 1; j < text.length; j += 1) {
    if (text[j] === '(') parens += 1;
    if (text[j] === ')' && --parens === 0) return { label: text.slice(at + 1, i), target: text.slice(i + 2, j), end: j + 1 };
  }
  return null;
}

// The repository path of a link's target read from docs/PAGE: `model.md#x` is `docs/model.md#x`,
// `../src/a.rs` is `src/a.rs`.
function repositoryPath(target, page) {
  const parts = ('docs/' + page).split('/').slice(0, -1);
  for (const part of target.split('/')) {
    if (part === '..') parts.pop(); else if (part !== '.' && part !== '') parts.push(part);
  }
  return parts.join('/') + (target.endsWith('/') ? '/' : '');
}

// A link of a docs page as the dashboard shows it (see markdownInline).
function docLink(label, target, page) {
  const children = markdownInline(label, page);
  if (/^[a-z]+:/i.test(target)) return el('a', { href: target, rel: 'noopener' }, ...children);
  const [file, anchor] = target.startsWith('#') ? ['docs/' + page, target.slice(1)] : [repositoryPath(target.split('#')[0], page), target.split('#')[1]];
  const inDocs = /^docs\/[^/]+\.md$/.test(file);
  if (inDocs) {
    const href = '/doc.html?page=' + encodeURIComponent(file.slice('docs/'.length)) + (anchor ? '#' + anchor : '');
    return el('a', { href, class: 'doc-link', title: file + (anchor ? '#' + anchor : '') }, ...children);
  }
  const shown = file.replace(/\/$/, '');
  const same = label.replace(/`/g, '').replace(/\/$/, '') === shown;
  return el('span', { class: 'repo-path', title: shown + ' in the repository (not served by the dashboard)' },
    ...children, ...(same ? [] : [' ', el('code', { class: 'path' }, shown)]));
}

// The anchor GitHub gives a heading: lower case, punctuation dropped, spaces as hyphens.
function headingAnchor(text) {
  return text.trim().toLowerCase().replace(/[^\p{L}\p{N}\s_-]/gu, '').replace(/\s/g, '-');
}
