use std::io::{self, Write};

use crate::enumerate::FormGrasp;
use crate::part::Finger;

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

/// Shortest text that reads back as the same double (Rust's `{}` for f64 round-trips).
fn num(x: f64) -> String {
    let s = format!("{x}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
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
        let o = &mut self.out;
        match self.format {
            RecordFormat::Jsonl => {
                o.write_all(b"{\"kind\": \"form\", \"features\": [")?;
                for (i, f) in g.features.iter().enumerate() {
                    if i > 0 {
                        o.write_all(b", ")?;
                    }
                    write!(o, "\"{f}\"")?;
                }
                write!(o, "], \"fingers\": {}, \"redundant\": {}, \"witness\": [", g.features.len(), g.redundant)?;
                for (i, f) in g.witness.iter().enumerate() {
                    if i > 0 {
                        o.write_all(b", ")?;
                    }
                    match f {
                        Finger::Vertex { vertex } => write!(o, "{{\"feature\": \"v{vertex}\"}}")?,
                        Finger::Edge { edge, t } => {
                            write!(o, "{{\"feature\": \"e{edge}\", \"t\": {}", num(t.value()))?;
                            if !t.is_double() {
                                write!(o, ", \"t_exact\": \"{}\"", t.to_fraction_string())?;
                            }
                            o.write_all(b"}")?;
                        }
                    }
                }
                o.write_all(b"]}\n")
            }
            RecordFormat::Csv => {
                o.write_all(b"form,")?;
                for (i, f) in g.features.iter().enumerate() {
                    if i > 0 {
                        o.write_all(b" ")?;
                    }
                    write!(o, "{f}")?;
                }
                write!(o, ",{},{},", g.features.len(), g.redundant)?;
                for (i, f) in g.witness.iter().enumerate() {
                    if i > 0 {
                        o.write_all(b" ")?;
                    }
                    match f {
                        Finger::Vertex { vertex } => write!(o, "v{vertex}")?,
                        Finger::Edge { edge, t } => {
                            if !t.is_double() {
                                write!(o, "e{edge}:{}", t.to_fraction_string())?
                            } else {
                                write!(o, "e{edge}:{}", num(t.value()))?
                            }
                        }
                    }
                }
                o.write_all(b"\n")
            }
        }
    }

    pub fn finish(mut self) -> io::Result<u64> {
        self.out.flush()?;
        Ok(self.written)
    }
}
