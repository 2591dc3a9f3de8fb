//! The sweep's tables: the one for a terminal (fitted to a width), `sweep.csv` and
//! `sweep.md`.

use super::{CaseRow, SweepReport};
use crate::modal::track::TrackPoint;
use crate::output::Table;
use crate::scenario::sweep::leaf;
use std::fmt::Write as _;

impl SweepReport {
    /// The table for a terminal: the case, its parameters and status, the span tensions,
    /// the tensioner force and ride metrics, then the tracked modes' frequencies (lowest
    /// harmonics first) as far as `max_width` characters allow; the columns left out are
    /// named under it (all of them are in `sweep.md` and `sweep.csv`).
    pub fn terminal_table(&self, max_width: usize) -> String {
        let mut cols: Vec<(String, Vec<String>)> = Vec::new();
        let col = |head: String, f: &dyn Fn(&CaseRow) -> String| -> (String, Vec<String>) {
            (head, self.cases.iter().map(f).collect())
        };
        cols.push(col("case".into(), &|c| c.name.clone()));
        for p in &self.parameters {
            cols.push(col(leaf(p).to_string(), &|c| c.values[p].to_string()));
        }
        cols.push(col("status".into(), &|c| c.status.clone()));
        for i in 0..self.spans() {
            cols.push(col(format!("span {} [N]", i + 1), &|c| {
                num(c.span_tensions_n.get(i).copied(), 0)
            }));
        }
        if self.has_tensioner() {
            cols.push(col("tensioner [N]".into(), &|c| {
                num(c.tensioner_force_n, 0)
            }));
        }
        if self.has_rides() {
            for (head, key) in [
                ("RMS [m/s²]", "accel_z_rms"),
                ("Wk RMS [m/s²]", "accel_z_rms_weighted_wk"),
            ] {
                cols.push(col(head.into(), &|c| num(self.ride(c, key), 4)));
            }
        }
        let width = |c: &(String, Vec<String>)| {
            c.1.iter()
                .chain([&c.0])
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
                + 2
        };
        let mut used: usize = cols.iter().map(width).sum();
        // Lowest harmonics first, then by family and span as the tracks are ordered.
        let mut order: Vec<usize> = (0..self.tracks.len()).collect();
        order.sort_by_key(|&i| (self.tracks[i].harmonic, i));
        let mut left_out = Vec::new();
        let mut shown = Vec::new();
        for i in order {
            let t = &self.tracks[i];
            let c = (
                format!("{} [Hz]", t.track_id),
                t.points
                    .iter()
                    .map(|p| {
                        p.as_ref()
                            .map_or(String::new(), |p| format!("{:.3}", p.freq_hz))
                    })
                    .collect(),
            );
            if used + width(&c) <= max_width {
                used += width(&c);
                shown.push((i, c));
            } else {
                left_out.push(t.track_id.clone());
            }
        }
        shown.sort_by_key(|(i, _)| *i);
        cols.extend(shown.into_iter().map(|(_, c)| c));
        let mut table = Table::new(cols.iter().map(|c| c.0.clone()));
        for k in 0..self.cases.len() {
            table.row(cols.iter().map(|c| c.1[k].clone()));
        }
        for m in &self.missing {
            let mut row = vec![m.name.clone()];
            row.extend(self.parameters.iter().map(|p| m.values[p].to_string()));
            row.push("missing".into());
            row.resize(cols.len(), String::new());
            table.row(row);
        }
        let mut out = format!("sweep of `{}`\n\n{table}", self.scenario);
        if !left_out.is_empty() {
            out += "\n";
            out += &wrap(
                &format!(
                    "{} more mode columns ({}) and every MAC: in sweep.md and sweep.csv \
                     (`--wide` prints sweep.md here)",
                    left_out.len(),
                    left_out.join(", ")
                ),
                max_width,
            );
        }
        if !self.missing.is_empty() {
            let _ = writeln!(
                out,
                "\nincomplete: {} of {} cases have no results (not run, or interrupted)",
                self.missing.len(),
                self.missing.len() + self.cases.len()
            );
        }
        for note in self.notes().lines() {
            out += "\n";
            out += &wrap(note, max_width);
        }
        out
    }

    /// `sweep.csv`: one row per case; per tracked mode its frequency and MAC columns.
    pub fn csv(&self) -> String {
        let mut head: Vec<String> = vec!["case".into()];
        head.extend(self.parameters.iter().cloned());
        head.push("status".into());
        head.extend((1..=self.spans()).map(|i| format!("span_{i}_tension_n")));
        if self.has_tensioner() {
            head.push("tensioner_force_n".into());
        }
        for t in &self.tracks {
            head.push(format!("{}_hz", t.track_id));
            head.push(format!("{}_mac", t.track_id));
        }
        if self.has_rides() {
            head.extend(Self::RIDE_KEYS.iter().map(|k| k.to_string()));
        }
        let mut out = head.join(",") + "\n";
        for (k, c) in self.cases.iter().enumerate() {
            let mut row: Vec<String> = vec![c.name.clone()];
            row.extend(self.parameters.iter().map(|p| c.values[p].to_string()));
            row.push(c.status.clone());
            row.extend((0..self.spans()).map(|i| num(c.span_tensions_n.get(i).copied(), 1)));
            if self.has_tensioner() {
                row.push(num(c.tensioner_force_n, 1));
            }
            for t in &self.tracks {
                let p = t.points[k].as_ref();
                row.push(num(p.map(|p| p.freq_hz), 4));
                row.push(num(p.and_then(|p| p.mac_to_previous), 4));
            }
            if self.has_rides() {
                row.extend(Self::RIDE_KEYS.iter().map(|key| num(self.ride(c, key), 5)));
            }
            out += &(row.join(",") + "\n");
        }
        for row in self.missing_rows(head.len()) {
            out += &(row.join(",") + "\n");
        }
        out
    }

    /// The rows of the cases without results, `width` cells each: their parameters and
    /// `missing`, the rest blank.
    fn missing_rows(&self, width: usize) -> impl Iterator<Item = Vec<String>> + '_ {
        self.missing.iter().map(move |m| {
            let mut row: Vec<String> = vec![m.name.clone()];
            row.extend(self.parameters.iter().map(|p| m.values[p].to_string()));
            row.push("missing".into());
            row.resize(width, String::new());
            row
        })
    }

    /// `sweep.md`: the table for people; a mode's cell is its frequency and the MAC to
    /// the previous case, marked where the track broke, was relabelled or crossed.
    pub fn markdown(&self) -> String {
        let mut head: Vec<String> = vec!["case".into()];
        head.extend(self.parameters.iter().map(|p| leaf(p).to_string()));
        head.push("status".into());
        head.extend((1..=self.spans()).map(|i| format!("span {i} [N]")));
        if self.has_tensioner() {
            head.push("tensioner [N]".into());
        }
        head.extend(
            self.tracks
                .iter()
                .map(|t| format!("{} [Hz] (MAC)", t.track_id)),
        );
        if self.has_rides() {
            head.extend(["RMS [m/s²]", "Wk RMS [m/s²]", "speed [m/s]"].map(String::from));
        }
        let mut out = format!("# Sweep of `{}`\n\n", self.scenario);
        out += &format!("| {} |\n", head.join(" | "));
        out += &format!("|{}\n", " --- |".repeat(head.len()));
        for (k, c) in self.cases.iter().enumerate() {
            let mut row: Vec<String> = vec![c.name.clone()];
            row.extend(self.parameters.iter().map(|p| c.values[p].to_string()));
            row.push(c.status.clone());
            row.extend((0..self.spans()).map(|i| num(c.span_tensions_n.get(i).copied(), 0)));
            if self.has_tensioner() {
                row.push(num(c.tensioner_force_n, 0));
            }
            for t in &self.tracks {
                row.push(t.points[k].as_ref().map_or(String::new(), cell));
            }
            if self.has_rides() {
                row.extend(Self::RIDE_KEYS.iter().map(|key| num(self.ride(c, key), 4)));
            }
            out += &format!("| {} |\n", row.join(" | "));
        }
        for row in self.missing_rows(head.len()) {
            out += &format!("| {} |\n", row.join(" | "));
        }
        if !self.missing.is_empty() {
            out += &format!(
                "\n**Incomplete**: {} of {} cases have no results (not run, or interrupted).\n",
                self.missing.len(),
                self.missing.len() + self.cases.len()
            );
        }
        out += "\nMAC: modal assurance criterion of the upper run's motion to the same track in the \
                previous case. † the MAC fell below 0.8 and the mode was taken by its label; \
                ‡ the shape was followed to a mode that carries another label; × the track crossed \
                another in frequency.\n";
        let notes = self.notes();
        if !notes.is_empty() {
            out += "\n## Notes\n\n";
            out += &notes;
        }
        out
    }
}

fn num(v: Option<f64>, digits: usize) -> String {
    v.map_or(String::new(), |v| format!("{v:.digits$}"))
}

/// `text` broken at spaces into lines of at most `width` characters (a longer word
/// stays whole), each ending in a newline.
fn wrap(text: &str, width: usize) -> String {
    let mut out = String::new();
    let mut line = String::new();
    for word in text.split(' ') {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            out += &line;
            out += "\n";
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line += word;
    }
    out + &line + "\n"
}

fn cell(p: &TrackPoint) -> String {
    let mut s = format!("{:.3}", p.freq_hz);
    if let Some(m) = p.mac_to_previous {
        let _ = write!(s, " ({m:.3})");
    }
    for (flag, mark) in [
        (p.broken, " †"),
        (p.relabelled, " ‡"),
        (!p.crossed.is_empty(), " ×"),
    ] {
        if flag {
            s.push_str(mark);
        }
    }
    s
}
