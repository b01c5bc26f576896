// A sortable table that draws only the rows in view (thousands of states, tens of thousands of
// arcs): fixed row height, a spacer as tall as all rows, the visible slice placed over it.

const ROW_H = 20;

// columns: [{key, title, width (CSS grid track), value(row) (sort key), text(row)}].
// options: {rowKey(row) -> string (the row's data-key), onClick(row)}.
export class Table {
  constructor(container, columns, options) {
    this.columns = columns;
    this.options = options;
    this.rows = [];
    this.sortKey = null;
    this.sortDir = 1;
    this.selectedKey = null;
    this.template = columns.map((c) => c.width).join(' ');
    this.head = document.createElement('div');
    this.head.className = 'table-head';
    this.head.style.gridTemplateColumns = this.template;
    for (const c of columns) {
      const h = document.createElement('button');
      h.type = 'button';
      h.className = 'table-col';
      h.dataset.col = c.key;
      h.textContent = c.title;
      h.addEventListener('click', () => this.sortBy(c.key));
      this.head.appendChild(h);
    }
    this.body = document.createElement('div');
    this.body.className = 'table-body';
    this.spacer = document.createElement('div');
    this.slice = document.createElement('div');
    this.slice.className = 'table-slice';
    this.body.append(this.spacer, this.slice);
    this.body.addEventListener('scroll', () => this.draw());
    container.replaceChildren(this.head, this.body);
    new ResizeObserver(() => this.draw()).observe(this.body);
  }

  // New rows (keeps the sort); draws from the top.
  setRows(rows) {
    this.rows = rows.slice();
    this.sort();
    this.draw();
  }

  // Sorts by a column; a second click on it reverses the order.
  sortBy(key) {
    this.sortDir = this.sortKey === key ? -this.sortDir : 1;
    this.sortKey = key;
    for (const h of this.head.children) {
      h.classList.toggle('asc', h.dataset.col === key && this.sortDir > 0);
      h.classList.toggle('desc', h.dataset.col === key && this.sortDir < 0);
    }
    this.sort();
    this.draw();
  }

  sort() {
    const c = this.columns.find((col) => col.key === this.sortKey);
    if (!c) return;
    const dir = this.sortDir;
    const keyed = this.rows.map((r, i) => ({ r, v: c.value(r), i }));
    keyed.sort((a, b) => {
      const x = a.v;
      const y = b.v;
      const cmp = typeof x === 'number' && typeof y === 'number' ? x - y : String(x).localeCompare(String(y));
      return dir * cmp || a.i - b.i;
    });
    this.rows = keyed.map((k) => k.r);
  }

  // Marks the row with this key (null: none) and scrolls it into view.
  select(key) {
    this.selectedKey = key;
    const i = key === null ? -1 : this.rows.findIndex((r) => this.options.rowKey(r) === key);
    if (i >= 0) {
      const top = i * ROW_H;
      if (top < this.body.scrollTop || top + ROW_H > this.body.scrollTop + this.body.clientHeight) {
        this.body.scrollTop = Math.max(0, top - this.body.clientHeight / 2);
      }
    }
    this.draw();
  }

  // The rows in view, with a few more above and below.
  draw() {
    this.spacer.style.height = `${this.rows.length * ROW_H}px`;
    const first = Math.max(0, Math.floor(this.body.scrollTop / ROW_H) - 5);
    const last = Math.min(this.rows.length, Math.ceil((this.body.scrollTop + this.body.clientHeight) / ROW_H) + 5);
    this.slice.style.transform = `translateY(${first * ROW_H}px)`;
    const out = [];
    for (let i = first; i < last; ++i) {
      const r = this.rows[i];
      const key = this.options.rowKey(r);
      const row = document.createElement('div');
      row.className = `table-row${key === this.selectedKey ? ' selected' : ''}`;
      row.style.gridTemplateColumns = this.template;
      row.dataset.key = key;
      for (const c of this.columns) {
        const cell = document.createElement('span');
        cell.textContent = c.text(r);
        cell.title = cell.textContent;
        row.appendChild(cell);
      }
      row.addEventListener('click', () => this.options.onClick(r));
      out.push(row);
    }
    this.slice.replaceChildren(...out);
  }
}
