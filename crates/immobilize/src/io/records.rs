//! Grasp records as JSONL and CSV (FORMATS.md): rendered without `core::fmt` on the hot
//! path, batch by batch, and written in order through a buffered sink.

use std::io::{self, Write};

use crate::enumerate::Enumerate;
use crate::grasp::Grasp;
use crate::kernel::ExactParam;
use crate::part::{Feature, Finger};
use crate::query::{Kind, Progress, Query};

/// Output format of grasp records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecordFormat {
    /// One JSON object per line.
    Jsonl,
    /// A header line, then `kind,features,fingers,redundant,witness` rows; features are
    /// space-separated (`e0 e5 v3`), the witness is `e0:0.42 e5:0.61 v3`.
    Csv,
}

impl RecordFormat {
    pub fn parse(s: &str) -> Option<RecordFormat> {
        match s {
            "jsonl" => Some(RecordFormat::Jsonl),
            "csv" => Some(RecordFormat::Csv),
            _ => None,
        }
    }
}

/// The kind of immobility the records report.
#[derive(Clone, Debug, PartialEq)]
pub enum RecordKind {
    /// Frictionless form closure.
    Form,
    /// Force closure with Coulomb friction `mu`.
    Force { mu: ExactParam },
    /// Second-order immobility with frictionless fingers (records carry where the normals
    /// meet: `meet`, `meet_region`, `clearance`).
    SecondOrder,
    /// Frictionless form closure ranked by robustness (`--rank margin`): records carry
    /// `margin` and `region`.
    FormRanked,
}

impl RecordKind {
    /// The records a query writes: its kind of immobility, ranked or not.
    pub fn of(q: &Query) -> RecordKind {
        match &q.kind {
            _ if q.rank.is_some() => RecordKind::FormRanked,
            Kind::Form => RecordKind::Form,
            Kind::Force(mu) => RecordKind::Force { mu: mu.clone() },
            Kind::SecondOrder => RecordKind::SecondOrder,
        }
    }
}

/// The fixed bytes of every record of one kind and format: what comes before the
/// features and what ends the line.
#[derive(Clone, Debug)]
pub struct RecordShape {
    format: RecordFormat,
    head: Vec<u8>,
    tail: Vec<u8>,
    header: &'static [u8],
}

impl RecordShape {
    /// The records of `gs`, rendered on this thread.
    pub fn render_all(&self, gs: &[Grasp]) -> Vec<u8> {
        // Form records with witnesses run 120 to 300 bytes.
        let mut buf = Vec::with_capacity(gs.len() * 320);
        for g in gs {
            self.render(g, &mut buf);
        }
        buf
    }

    pub fn new(format: RecordFormat, kind: &RecordKind) -> RecordShape {
        let (head, tail) = match (format, kind) {
            (RecordFormat::Jsonl, RecordKind::Form | RecordKind::FormRanked) => {
                (b"{\"kind\": \"form\", \"features\": [".to_vec(), b"]}\n".to_vec())
            }
            (RecordFormat::Jsonl, RecordKind::Force { mu }) => {
                let mut h = b"{\"kind\": \"force\", \"mu\": ".to_vec();
                num(&mut h, mu.value());
                if !mu.is_double() {
                    h.extend_from_slice(b", \"mu_exact\": \"");
                    h.extend_from_slice(mu.to_fraction_string().as_bytes());
                    h.push(b'"');
                }
                h.extend_from_slice(b", \"features\": [");
                (h, b"]}\n".to_vec())
            }
            (RecordFormat::Jsonl, RecordKind::SecondOrder) => {
                (b"{\"kind\": \"second-order\", \"features\": [".to_vec(), b"]}\n".to_vec())
            }
            (RecordFormat::Csv, RecordKind::Form | RecordKind::FormRanked) => (b"form,".to_vec(), b"\n".to_vec()),
            (RecordFormat::Csv, RecordKind::SecondOrder) => (b"second-order,".to_vec(), b"\n".to_vec()),
            (RecordFormat::Csv, RecordKind::Force { mu }) => {
                let mut t = b",".to_vec();
                if mu.is_double() {
                    num(&mut t, mu.value());
                } else {
                    t.extend_from_slice(mu.to_fraction_string().as_bytes());
                }
                t.push(b'\n');
                (b"force,".to_vec(), t)
            }
        };
        let header: &'static [u8] = match (format, kind) {
            (RecordFormat::Jsonl, _) => b"",
            (RecordFormat::Csv, RecordKind::Form) => b"kind,features,fingers,redundant,witness,quality\n",
            (RecordFormat::Csv, RecordKind::FormRanked) => b"kind,features,fingers,redundant,witness,margin,region,quality\n",
            (RecordFormat::Csv, RecordKind::SecondOrder) => {
                b"kind,features,fingers,redundant,witness,via,meet_x,meet_y,region_area,region_radius,clearance,quality\n"
            }
            (RecordFormat::Csv, RecordKind::Force { .. }) => b"kind,features,fingers,redundant,witness,mu,quality\n",
        };
        RecordShape { format, head, tail, header }
    }

    /// The CSV header line (with its newline); empty for JSONL.
    pub fn header(&self) -> &'static [u8] {
        self.header
    }

    /// Appends one record (with its newline) to `out`.
    pub fn render(&self, g: &Grasp, out: &mut Vec<u8>) {
        self.format.render_with(&self.head, &self.tail, g, out)
    }
}

/// Writes records of one kind to a byte sink.
pub struct RecordWriter<W: Write> {
    out: io::BufWriter<W>,
    shape: RecordShape,
    written: u64,
}

/// Shortest text that reads back as the same double: the text of Rust's `{}` for f64
/// (positional, never an exponent), with a `.0` where it would read as an integer. The
/// digits come from `ryu` (several times faster than `core::fmt` on the record path).
fn num(out: &mut Vec<u8>, x: f64) {
    if !x.is_finite() {
        let _ = write!(out, "{x}");
        return;
    }
    // Parameters repeat across records (a rectilinear part's witnesses sit at a quarter
    // or three quarters of their slots): a small per-thread table of texts already made.
    NUM_TEXTS.with(|cell| {
        let mut table = cell.borrow_mut();
        let bits = x.to_bits();
        let slot = &mut table[(bits ^ bits >> 29).wrapping_mul(0x9e37_79b9_7f4a_7c15) as usize >> (64 - NUM_SLOTS_LOG2)];
        if slot.bits == bits && slot.len > 0 {
            out.extend_from_slice(&slot.text[..slot.len as usize]);
            return;
        }
        let start = out.len();
        num_text(out, x);
        let text = &out[start..];
        if text.len() <= slot.text.len() {
            slot.text[..text.len()].copy_from_slice(text);
            (slot.bits, slot.len) = (bits, text.len() as u8);
        }
    })
}

const NUM_SLOTS_LOG2: u32 = 8;

#[derive(Clone, Copy)]
struct NumText {
    bits: u64,
    len: u8,
    text: [u8; 31],
}

thread_local! {
    static NUM_TEXTS: std::cell::RefCell<[NumText; 1 << NUM_SLOTS_LOG2]> =
        const { std::cell::RefCell::new([NumText { bits: 0, len: 0, text: [0; 31] }; 1 << NUM_SLOTS_LOG2]) };
}

/// [`num`] without the table: the digits from `ryu`, laid out positionally.
fn num_text(out: &mut Vec<u8>, x: f64) {
    let mut buf = ryu::Buffer::new();
    let s = buf.format_finite(x).as_bytes();
    let Some(e) = s.iter().position(|&c| c == b'e') else {
        out.extend_from_slice(s); // positional already, `.0` included
        return;
    };
    // `[-]d[.ddd]e[-]k`: lay the digits out around the decimal point.
    let (mantissa, exp) = (&s[..e], &s[e + 1..]);
    let (neg, mantissa) = match mantissa.first() {
        Some(b'-') => (true, &mantissa[1..]),
        _ => (false, mantissa),
    };
    let mut k: i32 = 0;
    let (eneg, exp) = match exp.first() {
        Some(b'-') => (true, &exp[1..]),
        _ => (false, exp),
    };
    for &c in exp {
        k = 10 * k + (c - b'0') as i32;
    }
    if eneg {
        k = -k;
    }
    let mut digits = [0u8; 24];
    let mut nd = 0;
    for &c in mantissa {
        if c != b'.' {
            digits[nd] = c;
            nd += 1;
        }
    }
    let digits = &digits[..nd];
    if neg {
        out.push(b'-');
    }
    let point = 1 + k; // digits before the decimal point
    if point <= 0 {
        out.extend_from_slice(b"0.");
        out.resize(out.len() + (-point) as usize, b'0');
        out.extend_from_slice(digits);
    } else if point as usize >= nd {
        out.extend_from_slice(digits);
        out.resize(out.len() + point as usize - nd, b'0');
        out.extend_from_slice(b".0");
    } else {
        out.extend_from_slice(&digits[..point as usize]);
        out.push(b'.');
        out.extend_from_slice(&digits[point as usize..]);
    }
}

/// [`num`], copying the text of the previous number when it is the same double: the
/// fingers of a witness often share one parameter.
fn num_again(out: &mut Vec<u8>, x: f64, prev: &mut Option<(u64, usize, usize)>) {
    if let Some((bits, a, b)) = *prev {
        if bits == x.to_bits() {
            let start = out.len();
            out.extend_from_within(a..b);
            *prev = Some((bits, start, out.len()));
            return;
        }
    }
    let start = out.len();
    num(out, x);
    *prev = Some((x.to_bits(), start, out.len()));
}

fn uint(out: &mut Vec<u8>, mut x: usize) {
    // Feature indices are short: one or two digits are a copy of known length (inlined;
    // a slice of a few bytes of unknown length is a call to memcpy).
    if x < 10 {
        out.push(b'0' + x as u8);
        return;
    }
    if x < 100 {
        out.extend_from_slice(&[b'0' + (x / 10) as u8, b'0' + (x % 10) as u8]);
        return;
    }
    let mut digits = [0u8; 20];
    let mut i = digits.len();
    while x > 0 {
        i -= 1;
        digits[i] = b'0' + (x % 10) as u8;
        x /= 10;
    }
    out.extend_from_slice(&digits[i..]);
}

fn feature(out: &mut Vec<u8>, f: &Feature) {
    let (c, i) = match *f {
        Feature::Edge(i) => (b'e', i),
        Feature::Vertex(i) => (b'v', i),
    };
    out.push(c);
    uint(out, i);
}

/// `"e0", "e5", "v3"], "fingers": 3`: the features of a JSONL record (after its `[`).
fn json_features(out: &mut Vec<u8>, features: &[Feature]) {
    for (i, f) in features.iter().enumerate() {
        if i > 0 {
            out.extend_from_slice(b", ");
        }
        out.push(b'"');
        feature(out, f);
        out.push(b'"');
    }
    out.extend_from_slice(b"], \"fingers\": ");
    uint(out, features.len());
}

/// `{"feature": "e0", "t_min": .., "t_max": ..}, {"feature": "v3"}`: one entry per finger
/// (with `"patch": k` before the ends when `patches` are given).
fn json_intervals(out: &mut Vec<u8>, features: &[Feature], iv: &[Option<(f64, f64)>], patches: Option<&[u32]>) {
    for (i, (f, x)) in features.iter().zip(iv).enumerate() {
        if i > 0 {
            out.extend_from_slice(b", ");
        }
        out.extend_from_slice(b"{\"feature\": \"");
        feature(out, f);
        out.push(b'"');
        if let Some((a, b)) = x {
            if let Some(p) = patches {
                out.extend_from_slice(b", \"patch\": ");
                uint(out, p[i] as usize);
            }
            out.extend_from_slice(b", \"t_min\": ");
            num(out, *a);
            out.extend_from_slice(b", \"t_max\": ");
            num(out, *b);
        }
        out.push(b'}');
    }
}

/// `e0:0.31:0.52 v3`: each edge finger's interval, vertex fingers by name.
fn region_text(out: &mut Vec<u8>, features: &[Feature], iv: &[Option<(f64, f64)>]) {
    for (i, (f, x)) in features.iter().zip(iv).enumerate() {
        if i > 0 {
            out.push(b' ');
        }
        feature(out, f);
        if let Some((a, b)) = x {
            out.push(b':');
            num(out, *a);
            out.push(b':');
            num(out, *b);
        }
    }
}

/// Records of the holding patch combinations (`immobilize regions`, thesis chapter 7).
#[derive(Clone, Debug)]
pub struct PatchShape {
    format: RecordFormat,
    head: Vec<u8>,
}

impl PatchShape {
    /// JSONL: `{"kind": "region", "epsilon": E, "features": [...], "fingers": k,
    /// "patches": [{"feature": "e0", "patch": 3, "t_min": .., "t_max": ..}, {"feature": "v5"}]}`.
    /// CSV: `kind,epsilon,features,fingers,patches,region` with patches `e0:3 v5`.
    pub fn new(format: RecordFormat, epsilon: f64) -> PatchShape {
        let mut head = Vec::new();
        match format {
            RecordFormat::Jsonl => {
                head.extend_from_slice(b"{\"kind\": \"region\", \"epsilon\": ");
                num(&mut head, epsilon);
                head.extend_from_slice(b", \"features\": [");
            }
            RecordFormat::Csv => {
                head.extend_from_slice(b"region,");
                num(&mut head, epsilon);
                head.push(b',');
            }
        }
        PatchShape { format, head }
    }

    pub fn header(&self) -> &'static [u8] {
        match self.format {
            RecordFormat::Jsonl => b"",
            RecordFormat::Csv => b"kind,epsilon,features,fingers,patches,region\n",
        }
    }

    /// One record: `patches[i]` is the patch index of feature i (ignored for vertices),
    /// `iv[i]` its interval.
    pub fn render(&self, features: &[Feature], patches: &[u32], iv: &[Option<(f64, f64)>], out: &mut Vec<u8>) {
        out.extend_from_slice(&self.head);
        match self.format {
            RecordFormat::Jsonl => {
                json_features(out, features);
                out.extend_from_slice(b", \"patches\": [");
                json_intervals(out, features, iv, Some(patches));
                out.extend_from_slice(b"]}\n");
            }
            RecordFormat::Csv => {
                for (i, f) in features.iter().enumerate() {
                    if i > 0 {
                        out.push(b' ');
                    }
                    feature(out, f);
                }
                out.push(b',');
                uint(out, features.len());
                out.push(b',');
                for (i, (f, x)) in features.iter().zip(iv).enumerate() {
                    if i > 0 {
                        out.push(b' ');
                    }
                    feature(out, f);
                    if x.is_some() {
                        out.push(b':');
                        uint(out, patches[i] as usize);
                    }
                }
                out.push(b',');
                region_text(out, features, iv);
                out.push(b'\n');
            }
        }
    }
}

impl RecordFormat {
    /// Appends one form-closure record (with its newline) to `out`.
    pub fn render(self, g: &Grasp, out: &mut Vec<u8>) {
        RecordShape::new(self, &RecordKind::Form).render(g, out)
    }

    fn render_with(self, head: &[u8], tail: &[u8], g: &Grasp, out: &mut Vec<u8>) {
        let boolean = |b: bool| if b { &b"true"[..] } else { &b"false"[..] };
        match self {
            RecordFormat::Jsonl => {
                out.extend_from_slice(head);
                json_features(out, &g.features);
                out.extend_from_slice(b", \"redundant\": ");
                out.extend_from_slice(boolean(g.redundant));
                out.extend_from_slice(b", \"witness\": [");
                let mut prev = None;
                for (i, f) in g.witness.iter().enumerate() {
                    if i > 0 {
                        out.extend_from_slice(b", ");
                    }
                    match f {
                        Finger::Vertex { vertex } => {
                            out.extend_from_slice(b"{\"feature\": \"v");
                            uint(out, *vertex);
                            out.extend_from_slice(b"\"}");
                        }
                        Finger::Edge { edge, t } => {
                            out.extend_from_slice(b"{\"feature\": \"e");
                            uint(out, *edge);
                            out.extend_from_slice(b"\", \"t\": ");
                            num_again(out, t.value(), &mut prev);
                            if !t.is_double() {
                                out.extend_from_slice(b", \"t_exact\": \"");
                                out.extend_from_slice(t.to_fraction_string().as_bytes());
                                out.push(b'"');
                            }
                            out.push(b'}');
                        }
                    }
                }
                // The tail closes the witness list, or the region list that follows it.
                let mut tail = tail;
                if let Some(r) = g.region.as_ref().filter(|r| r.exact.is_some()) {
                    // No box of doubles holds: the exact witness only.
                    out.extend_from_slice(b"], \"margin\": ");
                    num(out, r.margin);
                    out.extend_from_slice(b", \"region\": null");
                    tail = &tail[1..];
                } else if let Some(r) = &g.region {
                    out.extend_from_slice(b"], \"margin\": ");
                    num(out, r.margin);
                    out.extend_from_slice(b", \"region\": [");
                    json_intervals(out, &g.features, &r.intervals, None);
                }
                match &g.meet {
                    None => out.extend_from_slice(tail),
                    Some(m) => {
                        out.extend_from_slice(b"], \"via\": \"");
                        out.extend_from_slice(m.via.name().as_bytes());
                        if m.point[0].is_finite() {
                            out.extend_from_slice(b"\", \"meet\": [");
                            num(out, m.point[0]);
                            out.extend_from_slice(b", ");
                            num(out, m.point[1]);
                            out.extend_from_slice(b"], \"meet_region\": {\"area\": ");
                            num(out, m.area);
                            out.extend_from_slice(b", \"radius\": ");
                            num(out, m.radius);
                            out.extend_from_slice(b"}, \"clearance\": ");
                        } else {
                            out.extend_from_slice(b"\", \"meet\": null, \"meet_region\": null, \"clearance\": ");
                        }
                        if m.clearance.is_finite() {
                            num(out, m.clearance);
                        } else {
                            out.extend_from_slice(b"null");
                        }
                        out.extend_from_slice(&tail[1..]);
                    }
                }
            }
            RecordFormat::Csv => {
                out.extend_from_slice(head);
                for (i, f) in g.features.iter().enumerate() {
                    if i > 0 {
                        out.push(b' ');
                    }
                    feature(out, f);
                }
                out.push(b',');
                uint(out, g.features.len());
                out.push(b',');
                out.extend_from_slice(boolean(g.redundant));
                out.push(b',');
                let mut prev = None;
                for (i, f) in g.witness.iter().enumerate() {
                    if i > 0 {
                        out.push(b' ');
                    }
                    match f {
                        Finger::Vertex { vertex } => {
                            out.push(b'v');
                            uint(out, *vertex);
                        }
                        Finger::Edge { edge, t } => {
                            out.push(b'e');
                            uint(out, *edge);
                            out.push(b':');
                            if t.is_double() {
                                num_again(out, t.value(), &mut prev);
                            } else {
                                out.extend_from_slice(t.to_fraction_string().as_bytes());
                            }
                        }
                    }
                }
                if let Some(r) = &g.region {
                    out.push(b',');
                    num(out, r.margin);
                    out.push(b',');
                    if r.exact.is_none() {
                        region_text(out, &g.features, &r.intervals);
                    }
                }
                if let Some(m) = &g.meet {
                    out.push(b',');
                    out.extend_from_slice(m.via.name().as_bytes());
                    for x in [m.point[0], m.point[1], m.area, m.radius, m.clearance] {
                        out.push(b',');
                        if x.is_finite() {
                            num(out, x);
                        }
                    }
                }
                out.extend_from_slice(tail);
            }
        }
        // The quality closes the record: `, "quality": q}` (JSONL) or the last column.
        let closing: &[u8] = match self {
            RecordFormat::Jsonl => b"}\n",
            RecordFormat::Csv => b"\n",
        };
        if g.quality.is_finite() || self == RecordFormat::Csv {
            debug_assert!(out.ends_with(closing));
            out.truncate(out.len() - closing.len());
            match self {
                RecordFormat::Jsonl => out.extend_from_slice(b", \"quality\": "),
                RecordFormat::Csv => out.push(b','),
            }
            if g.quality.is_finite() {
                num(out, g.quality);
            }
            out.extend_from_slice(closing);
        }
    }
}

impl<W: Write> RecordWriter<W> {
    /// A writer of form-closure records.
    pub fn new(sink: W, format: RecordFormat) -> io::Result<RecordWriter<W>> {
        RecordWriter::of_kind(sink, format, &RecordKind::Form)
    }

    /// A writer of records of `kind`.
    pub fn of_kind(sink: W, format: RecordFormat, kind: &RecordKind) -> io::Result<RecordWriter<W>> {
        let shape = RecordShape::new(format, kind);
        let mut w = RecordWriter { out: io::BufWriter::with_capacity(1 << 16, sink), shape, written: 0 };
        w.out.write_all(w.shape.header())?;
        Ok(w)
    }

    pub fn written(&self) -> u64 {
        self.written
    }

    /// Every record `q` asks of `part`, rendered on the worker threads and written in
    /// order ([`Enumerate::grasps_rendered`]: for a polygon's form closure, the pipeline
    /// in which the calling thread enumerates while the workers build each batch's
    /// witnesses and render its records). `progress` as there.
    pub fn write<P: Enumerate<Grasp = Grasp> + ?Sized>(
        &mut self,
        part: &P,
        q: &Query,
        progress: Progress<'_>,
    ) -> io::Result<()> {
        let shape = &self.shape;
        let (out, written) = (&mut self.out, &mut self.written);
        part.grasps_rendered(q, &|gs: &[Grasp]| (shape.render_all(gs), gs.len()), &mut |(bytes, k)| {
            *written += k as u64;
            out.write_all(&bytes)
        }, progress)
    }

    /// A batch of records, rendered in parallel and written in order.
    pub fn write_batch(&mut self, gs: &[Grasp]) -> io::Result<()> {
        use rayon::prelude::*;
        let shape = &self.shape;
        // Chunks above the BufWriter's 64 KiB go to the sink without a copy into it.
        let parts: Vec<Vec<u8>> = gs.par_chunks(1024).map(|c| shape.render_all(c)).collect();
        self.written += gs.len() as u64;
        for p in parts {
            self.out.write_all(&p)?;
        }
        Ok(())
    }

    pub fn finish(mut self) -> io::Result<u64> {
        self.out.flush()?;
        Ok(self.written)
    }
}

#[cfg(test)]
mod tests {
    use super::{num, uint};

    #[test]
    fn uint_writes_the_decimal_digits() {
        let mut xs: Vec<usize> = (0..2100).collect();
        xs.extend([9_999, 10_000, 65_535, 1 << 32, usize::MAX]);
        for x in xs {
            let mut out = b"x".to_vec();
            uint(&mut out, x);
            assert_eq!(out, format!("x{x}").into_bytes());
        }
    }

    #[test]
    fn repeated_parameters_are_written_like_the_others() {
        use crate::grasp::Grasp;
        use crate::part::{Feature, Finger};
        let g = Grasp {
            features: vec![Feature::Edge(0), Feature::Edge(2), Feature::Edge(5), Feature::Edge(7)],
            redundant: false,
            witness: vec![Finger::edge(0, 0.25), Finger::edge(2, 0.25), Finger::edge(5, 1.0 / 3.0), Finger::edge(7, 0.25)],
            meet: None,
            region: None,
            quality: f64::NAN,
        };
        let mut jsonl = Vec::new();
        super::RecordFormat::Jsonl.render(&g, &mut jsonl);
        assert_eq!(
            String::from_utf8(jsonl).unwrap(),
            "{\"kind\": \"form\", \"features\": [\"e0\", \"e2\", \"e5\", \"e7\"], \"fingers\": 4, \"redundant\": false, \
             \"witness\": [{\"feature\": \"e0\", \"t\": 0.25}, {\"feature\": \"e2\", \"t\": 0.25}, \
             {\"feature\": \"e5\", \"t\": 0.3333333333333333}, {\"feature\": \"e7\", \"t\": 0.25}]}\n"
        );
        let mut csv = Vec::new();
        super::RecordFormat::Csv.render(&g, &mut csv);
        assert_eq!(
            String::from_utf8(csv).unwrap(),
            "form,e0 e2 e5 e7,4,false,e0:0.25 e2:0.25 e5:0.3333333333333333 e7:0.25,\n"
        );
        // A computed quality closes the record.
        let q = Grasp { quality: 0.125, ..g.clone() };
        let (mut jsonl, mut csv) = (Vec::new(), Vec::new());
        super::RecordFormat::Jsonl.render(&q, &mut jsonl);
        super::RecordFormat::Csv.render(&q, &mut csv);
        assert!(String::from_utf8(jsonl).unwrap().ends_with("\"t\": 0.25}], \"quality\": 0.125}\n"));
        assert!(String::from_utf8(csv).unwrap().ends_with("e7:0.25,0.125\n"));
    }

    /// Rust's `{}` for f64, with `.0` appended where it reads as an integer.
    fn display(x: f64) -> String {
        let mut s = format!("{x}");
        if !s.contains(['.', 'e', 'i', 'N']) {
            s.push_str(".0");
        }
        s
    }

    #[test]
    fn num_writes_the_text_of_display() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut xs = vec![0.0, -0.0, 1.0, -1.0, 0.5, 0.1, 1e-7, 1e-5, 1e-4, 1e15, 1e16, 1e17, 1e21, 1e22, 123456.0,
            f64::MAX, f64::MIN_POSITIVE, 5e-324, -5e-324, 0.4166666666666667, f64::NAN, f64::INFINITY,
            f64::NEG_INFINITY, 2.0f64.powi(53), 2.0f64.powi(53) + 2.0, 1.0 / 3.0];
        for _ in 0..200_000 {
            let bits = next();
            xs.push(f64::from_bits(bits));
            // Values of every decimal magnitude, and short decimals.
            let m = (next() % 2_000_001) as f64 / 1000.0;
            xs.push(m * 10f64.powi((next() % 60) as i32 - 30));
        }
        let mut ties = 0;
        for x in &xs {
            let x = *x;
            let mut out = Vec::new();
            num(&mut out, x);
            // Again, from the table of texts already made (or after a collision there).
            let mut again = Vec::new();
            num(&mut again, x);
            assert_eq!(out, again, "{x:e}");
            let (got, want) = (String::from_utf8(out).unwrap(), display(x));
            if got != want {
                // Only where two shortest texts are equally near (ryu and core::fmt break the
                // tie differently): same length, positional, and the same double.
                assert_eq!(got.len(), want.len(), "{x:e}: {got} vs {want}");
                assert!(!got.contains('e'), "{got}");
                assert_eq!(got.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x:e}: {got}");
                ties += 1;
            }
        }
        assert!(ties < xs.len() / 1000, "{ties} differences");
    }
}
