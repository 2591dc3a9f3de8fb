//! Text boxes of an SVG figure, estimated from the markup alone (not from the code that
//! laid it out): each `<text>`'s anchor point, font size, anchor and rotation, its width
//! from DejaVu Sans' advance widths by character class (digits 0.636 em, lower case
//! ≈ 0.6 em, upper case ≈ 0.7 em, narrow glyphs ≈ 0.3 em), its height the em box from
//! the ascender (0.76 em above the baseline) to the descender (0.24 em below).

#[derive(Debug, Clone, PartialEq)]
pub struct TextBox {
    pub text: String,
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl TextBox {
    /// Whether the two boxes share area (touching edges do not count).
    pub fn intersects(&self, o: &TextBox) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
}

/// Advance width of `c` in em (DejaVu Sans, rounded by class).
fn advance_em(c: char) -> f64 {
    match c {
        ' ' | '.' | ',' | ':' | ';' | '\'' | '|' | '!' => 0.32,
        'i' | 'j' | 'l' | 'I' | 'f' | 't' | 'r' | '(' | ')' | '[' | ']' => 0.4,
        '0'..='9' => 0.636,
        'm' | 'w' | 'M' | 'W' | '@' | '%' | '—' => 0.95,
        'A'..='Z' => 0.72,
        _ => 0.62,
    }
}

fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    Some(tag[start..].split('"').next()?.to_string())
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Every non-empty `<text>` of `svg` as a box in the SVG's pixel space.
pub fn boxes(svg: &str) -> Vec<TextBox> {
    let mut out = Vec::new();
    for piece in svg.split("<text").skip(1) {
        let Some((tag, rest)) = piece.split_once('>') else {
            continue;
        };
        let text = unescape(rest.split("</text>").next().unwrap_or("").trim());
        if text.is_empty() {
            continue;
        }
        let num = |n: &str| attr(tag, n).and_then(|v| v.parse::<f64>().ok());
        let (Some(x), Some(y), Some(size)) = (num("x"), num("y"), num("font-size")) else {
            continue;
        };
        let width = size * text.chars().map(advance_em).sum::<f64>();
        let x0 = match attr(tag, "text-anchor").as_deref() {
            Some("middle") => x - 0.5 * width,
            Some("end") => x - width,
            _ => x,
        };
        // The baseline from plotters' `dy` (0.76em: top-anchored, 0.5ex: centred,
        // -0.5ex: bottom-anchored; an ex is taken as half an em).
        let dy = match attr(tag, "dy").as_deref() {
            Some("0.76em") => 0.76 * size,
            Some("0.5ex") => 0.25 * size,
            Some("-0.5ex") => -0.25 * size,
            _ => 0.0,
        };
        let (top, bottom) = (y + dy - 0.76 * size, y + dy + 0.24 * size);
        let (mut b0, mut b1) = ((x0, top), (x0 + width, bottom));
        // A quarter turn about (x, y) (the y axis' label; SVG angles turn clockwise).
        let sign = match attr(tag, "transform") {
            Some(t) if t.starts_with("rotate(270") => Some(1.0),
            Some(t) if t.starts_with("rotate(90") => Some(-1.0),
            _ => None,
        };
        if let Some(s) = sign {
            let turn = |(px, py): (f64, f64)| (x + s * (py - y), y - s * (px - x));
            let (p, q) = (turn(b0), turn(b1));
            b0 = (p.0.min(q.0), p.1.min(q.1));
            b1 = (p.0.max(q.0), p.1.max(q.1));
        }
        out.push(TextBox {
            text,
            x0: b0.0,
            y0: b0.1,
            x1: b1.0,
            y1: b1.1,
        });
    }
    out
}

/// The pairs of text boxes of `svg` that intersect.
pub fn overlaps(svg: &str) -> Vec<(TextBox, TextBox)> {
    let b = boxes(svg);
    let mut pairs = Vec::new();
    for i in 0..b.len() {
        for j in i + 1..b.len() {
            if b[i].intersects(&b[j]) {
                pairs.push((b[i].clone(), b[j].clone()));
            }
        }
    }
    pairs
}

/// Panics naming the file and the first overlapping labels, if any.
pub fn assert_no_overlap(path: &std::path::Path) {
    let svg = std::fs::read_to_string(path).unwrap();
    let found = overlaps(&svg);
    assert!(
        found.is_empty(),
        "{}: {} pairs of text boxes intersect, e.g. {}",
        path.display(),
        found.len(),
        found
            .iter()
            .take(4)
            .map(|(a, b)| format!("`{}` and `{}`", a.text, b.text))
            .collect::<Vec<_>>()
            .join(", ")
    );
}
