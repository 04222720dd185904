use std::io::{self, Write};

use crate::enumerate::FormGrasp;
use crate::part::{Feature, Finger};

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

/// Writes records of one kind to a byte sink.
pub struct RecordWriter<W: Write> {
    out: io::BufWriter<W>,
    format: RecordFormat,
    written: u64,
}

/// Shortest text that reads back as the same double (Rust's `{}` for f64 round-trips),
/// with a `.0` where it would read as an integer.
fn num(out: &mut Vec<u8>, x: f64) {
    let start = out.len();
    let _ = write!(out, "{x}");
    if !out[start..].iter().any(|&c| c == b'.' || c == b'e' || c == b'i' || c == b'N') {
        out.extend_from_slice(b".0");
    }
}

fn uint(out: &mut Vec<u8>, mut x: usize) {
    let mut digits = [0u8; 20];
    let mut i = digits.len();
    loop {
        i -= 1;
        digits[i] = b'0' + (x % 10) as u8;
        x /= 10;
        if x == 0 {
            break;
        }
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

impl RecordFormat {
    /// Appends one form-closure record (with its newline) to `out`.
    pub fn render(self, g: &FormGrasp, out: &mut Vec<u8>) {
        let boolean = |b: bool| if b { &b"true"[..] } else { &b"false"[..] };
        match self {
            RecordFormat::Jsonl => {
                out.extend_from_slice(b"{\"kind\": \"form\", \"features\": [");
                for (i, f) in g.features.iter().enumerate() {
                    if i > 0 {
                        out.extend_from_slice(b", ");
                    }
                    out.push(b'"');
                    feature(out, f);
                    out.push(b'"');
                }
                out.extend_from_slice(b"], \"fingers\": ");
                uint(out, g.features.len());
                out.extend_from_slice(b", \"redundant\": ");
                out.extend_from_slice(boolean(g.redundant));
                out.extend_from_slice(b", \"witness\": [");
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
                            num(out, t.value());
                            if !t.is_double() {
                                out.extend_from_slice(b", \"t_exact\": \"");
                                out.extend_from_slice(t.to_fraction_string().as_bytes());
                                out.push(b'"');
                            }
                            out.push(b'}');
                        }
                    }
                }
                out.extend_from_slice(b"]}\n");
            }
            RecordFormat::Csv => {
                out.extend_from_slice(b"form,");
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
                                num(out, t.value());
                            } else {
                                out.extend_from_slice(t.to_fraction_string().as_bytes());
                            }
                        }
                    }
                }
                out.push(b'\n');
            }
        }
    }
}

impl<W: Write> RecordWriter<W> {
    pub fn new(sink: W, format: RecordFormat) -> io::Result<RecordWriter<W>> {
        let mut w = RecordWriter { out: io::BufWriter::with_capacity(1 << 16, sink), format, written: 0 };
        if format == RecordFormat::Csv {
            writeln!(w.out, "kind,features,fingers,redundant,witness")?;
        }
        Ok(w)
    }

    pub fn written(&self) -> u64 {
        self.written
    }

    /// One form-closure record.
    pub fn form(&mut self, g: &FormGrasp) -> io::Result<()> {
        self.written += 1;
        let mut buf = Vec::with_capacity(256);
        self.format.render(g, &mut buf);
        self.out.write_all(&buf)
    }

    /// A batch of records, rendered in parallel and written in order.
    pub fn form_batch(&mut self, gs: &[FormGrasp]) -> io::Result<()> {
        use rayon::prelude::*;
        let format = self.format;
        let parts: Vec<Vec<u8>> = gs
            .par_chunks(256)
            .map(|c| {
                let mut buf = Vec::with_capacity(c.len() * 160);
                for g in c {
                    format.render(g, &mut buf);
                }
                buf
            })
            .collect();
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
