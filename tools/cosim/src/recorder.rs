//! The result CSV: a header, then one row per communication point, streamed through a
//! buffered writer that is flushed at least every half second of wall time, so a failure or a
//! kill loses at most that much. The recorder counts the bytes its writer accepted, so after a
//! failed write (a full disk) it knows how many rows are complete on it
//! ([`Recorder::rows_written`]), not only how many it was given.
//!
//! A cell is a number (`f64` in its shortest round-trip form: Real, Float32, the integers up
//! to 32 bits, Booleans as 0/1), an FMI 3.0 Int64, UInt64 or Enumeration as its exact decimal
//! digits, a String's text quoted, or a Binary's bytes as quoted lowercase hex (`"666f6f"`,
//! how FMI 3.0 writes Binary start values).

use std::collections::VecDeque;
use std::io::{self, Write};
use std::time::{Duration, Instant};

const FLUSH_INTERVAL: Duration = Duration::from_millis(500);
/// How often (wall time) the clock is read to decide on a flush. Reading it every row costs
/// more than formatting a number; rows are counted between reads so that a fast simulation
/// reads it about every 10 ms and a slow one (a row longer than that) every row.
const CLOCK_CHECK: Duration = Duration::from_millis(10);
/// At most this many rows between two clock reads.
const MAX_ROWS_BETWEEN_CHECKS: u64 = 4096;

/// A writer that counts the bytes its inner writer accepted.
struct Counted<W> {
    inner: W,
    accepted: u64,
}

impl<W: Write> Write for Counted<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.accepted += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

pub struct Recorder<W: Write> {
    out: io::BufWriter<Counted<W>>,
    /// Bytes given to the buffer so far, and the end offsets of the rows the writer has not
    /// accepted whole yet (at most a buffer's worth: its capacity stops growing).
    given: u64,
    pending: VecDeque<u64>,
    /// Rows the writer accepted whole.
    written: u64,
    /// The row being formatted, reused (one `write_all` per row instead of one formatted
    /// write per number).
    line: Vec<u8>,
    last_flush: Instant,
    /// When the clock was last read, at which row, and the row of the next read.
    last_check: Instant,
    last_check_row: u64,
    next_check_row: u64,
    rows: u64,
    time_scale: f64,
    /// The rows as numbers too ([`Recorder::capturing`]).
    captured: Option<Recorded>,
}

/// A run's rows as numbers, column by column (`time` first): exactly the values its CSV holds,
/// which prints each number as its shortest round-trip form, so reading the CSV back gives
/// these bits. What a caller that analyses the run keeps instead of reading its CSV again.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recorded {
    /// `time`, then `INSTANCE.VARIABLE` per recorded column (the CSV's header).
    pub names: Vec<String>,
    /// One vector per name, one value per row; a text or Binary cell is NaN here, an Int64 or
    /// UInt64 the nearest `f64` (the CSV has its exact digits).
    pub columns: Vec<Vec<f64>>,
    /// The first column that held a text (a String or Binary variable), if one did.
    pub text_column: Option<String>,
}

/// Decimal digits that print `t0 + n*h` without binary noise (e.g. 0.30000000000000004 for
/// h = 0.1): six more than the step's own.
fn time_scale(step: f64) -> f64 {
    let digits = (6.0 - step.log10().floor()).clamp(0.0, 15.0);
    10f64.powi(digits as i32)
}

impl<W: Write> Recorder<W> {
    /// Writes the header `time,<columns...>`.
    pub fn new(out: W, columns: &[String], step: f64) -> io::Result<Self> {
        let mut out = io::BufWriter::with_capacity(
            1 << 16,
            Counted {
                inner: out,
                accepted: 0,
            },
        );
        out.write_all(b"time")?;
        for c in columns {
            out.write_all(b",")?;
            write_field(&mut out, c)?;
        }
        out.write_all(b"\n")?;
        out.flush()?;
        Ok(Recorder {
            given: out.get_ref().accepted,
            out,
            pending: VecDeque::with_capacity(1024),
            written: 0,
            line: Vec::with_capacity(256),
            last_flush: Instant::now(),
            last_check: Instant::now(),
            last_check_row: 0,
            next_check_row: 1,
            rows: 0,
            time_scale: time_scale(step),
            captured: None,
        })
    }

    /// Keeps every row as numbers as well ([`Recorded`], taken with [`Recorder::take_recorded`]),
    /// room made for `rows` of them (the run's communication points: no copying as they grow).
    pub fn capturing(mut self, columns: &[String], rows: usize) -> Self {
        let names: Vec<String> = std::iter::once("time".to_owned())
            .chain(columns.iter().cloned())
            .collect();
        self.captured = Some(Recorded {
            // Each its own room (`vec![v; n]` clones `v`, and a clone keeps no capacity).
            columns: (0..names.len()).map(|_| Vec::with_capacity(rows)).collect(),
            names,
            text_column: None,
        });
        self
    }

    /// The rows kept so far ([`Recorder::capturing`]; `None` without it).
    pub fn take_recorded(&mut self) -> Option<Recorded> {
        self.captured.take()
    }

    /// Writes one row of numbers ([`Recorder::row_cells`]).
    pub fn row(&mut self, time: f64, values: impl Iterator<Item = f64>) -> io::Result<()> {
        self.row_cells(time, values.map(Cell::Number))
    }

    /// Writes one row; no allocation once the line buffer has grown to the row's length.
    /// Every number is printed exactly as `format!("{v:?}")` prints it (shortest round-trip);
    /// every text quoted, with its quotes doubled (RFC 4180), so a comma, quote or line break
    /// in it stays inside its field.
    pub fn row_cells<'a>(
        &mut self,
        time: f64,
        values: impl Iterator<Item = Cell<'a>>,
    ) -> io::Result<()> {
        let t = (time * self.time_scale).round() / self.time_scale;
        let line = &mut self.line;
        line.clear();
        push_f64(line, t);
        let mut captured = self.captured.as_mut().map(|c| c.row(t));
        for (column, v) in (1..).zip(values) {
            line.push(b',');
            let number = match v {
                Cell::Number(v) => {
                    push_f64(line, v);
                    v
                }
                Cell::Int(v) => {
                    let _ = write!(line, "{v}");
                    v as f64
                }
                Cell::UInt(v) => {
                    let _ = write!(line, "{v}");
                    v as f64
                }
                Cell::Text(text) => {
                    push_quoted(line, text);
                    f64::NAN
                }
                Cell::Bytes(bytes) => {
                    push_hex(line, bytes);
                    f64::NAN
                }
            };
            if let Some(captured) = captured.as_mut() {
                let text = matches!(v, Cell::Text(_) | Cell::Bytes(_));
                captured.push(column, number, text);
            }
        }
        line.push(b'\n');
        self.given += line.len() as u64;
        self.pending.push_back(self.given);
        let written = self.out.write_all(line);
        self.confirm();
        written?;
        self.rows += 1;
        if self.rows >= self.next_check_row {
            self.check_clock()?;
        }
        Ok(())
    }

    /// Flushes if the interval has passed, and plans the next clock read from the rows'
    /// pace since the last one: the flush is never later than the interval plus about
    /// [`CLOCK_CHECK`] (or one row, if a row takes longer).
    fn check_clock(&mut self) -> io::Result<()> {
        let now = Instant::now();
        let rows = self.rows - self.last_check_row;
        let per_row = now.duration_since(self.last_check) / rows.max(1) as u32;
        let stride = if per_row.is_zero() {
            MAX_ROWS_BETWEEN_CHECKS
        } else {
            (CLOCK_CHECK.as_nanos() / per_row.as_nanos()).clamp(1, MAX_ROWS_BETWEEN_CHECKS.into())
                as u64
        };
        self.last_check = now;
        self.last_check_row = self.rows;
        self.next_check_row = self.rows + stride;
        if now.duration_since(self.last_flush) >= FLUSH_INTERVAL {
            self.flush()?;
        }
        Ok(())
    }

    pub fn flush(&mut self) -> io::Result<()> {
        self.last_flush = Instant::now();
        self.out.flush()
    }

    /// Rows given to the recorder.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Rows its writer accepted whole: after a failed write, the complete rows on the disk
    /// (fewer than [`Recorder::rows`] by what the buffer held; a row cut short is not counted).
    pub fn rows_written(&mut self) -> u64 {
        self.confirm();
        self.written
    }

    /// Counts the pending rows the writer has accepted whole.
    fn confirm(&mut self) {
        let accepted = self.out.get_ref().accepted;
        while self.pending.front().is_some_and(|end| *end <= accepted) {
            self.pending.pop_front();
            self.written += 1;
        }
    }
}

impl Recorded {
    /// Starts a row at time `t`.
    fn row(&mut self, t: f64) -> &mut Recorded {
        self.columns[0].push(t);
        self
    }

    /// The row's value in `column` (1 = the first after `time`).
    fn push(&mut self, column: usize, value: f64, text: bool) {
        self.columns[column].push(value);
        if text && self.text_column.is_none() {
            self.text_column = Some(self.names[column].clone());
        }
    }
}

/// One recorded value: a number (Real, Float32, an integer up to 32 bits, Boolean as 0/1), a
/// 64-bit integer (Int64 or Enumeration, UInt64), the text of a String, or the bytes of a
/// Binary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell<'a> {
    Number(f64),
    Int(i64),
    UInt(u64),
    Text(&'a str),
    Bytes(&'a [u8]),
}

/// Appends `bytes` as a quoted field of lowercase hex digits (no quote to double in it).
fn push_hex(line: &mut Vec<u8>, bytes: &[u8]) {
    const DIGITS: &[u8; 16] = b"0123456789abcdef";
    line.push(b'"');
    for b in bytes {
        line.push(DIGITS[usize::from(b >> 4)]);
        line.push(DIGITS[usize::from(b & 15)]);
    }
    line.push(b'"');
}

/// Appends `text` as a quoted CSV field: `"`, the text with each `"` doubled, `"`.
fn push_quoted(line: &mut Vec<u8>, text: &str) {
    line.push(b'"');
    for piece in text.split_inclusive('"') {
        line.extend_from_slice(piece.as_bytes());
        if piece.ends_with('"') {
            line.push(b'"');
        }
    }
    line.push(b'"');
}

/// Appends `v` exactly as `format!("{v:?}")` would: the shortest digits that parse back to
/// the same bits (zmij), in std's layout: plain decimal with at least one fractional digit
/// for `1e-4 <= |v| < 1e16` and zero, else `1.5e-7` / `1e22` (no `+`, no exponent padding);
/// `NaN`, `inf`, `-inf`.
fn push_f64(line: &mut Vec<u8>, v: f64) {
    if !v.is_finite() {
        line.extend_from_slice(match () {
            _ if v.is_nan() => b"NaN".as_slice(),
            _ if v > 0.0 => b"inf",
            _ => b"-inf",
        });
        return;
    }
    if v == 0.0 {
        // Outputs that are 0 by design (a subject's variables under another subject) are
        // common columns; `{v:?}` prints them so.
        line.extend_from_slice(if v.is_sign_negative() {
            b"-0.0"
        } else {
            b"0.0"
        });
        return;
    }
    let mut buffer = zmij::Buffer::new();
    let s = buffer.format_finite(v).as_bytes();
    if is_tie(v, s) {
        // Two shortest candidates, equally close: zmij takes the even one, std the upper.
        // Rare (a value with few fractional bits and 17 digits, e.g. 233115890514796.125).
        let _ = write!(line, "{v:?}");
        return;
    }
    let a = v.abs();
    if a == 0.0 || (1e-4..1e16).contains(&a) {
        // zmij prints this range (it uses decimal notation for 1e-5 <= |v| < 1e16) as std.
        line.extend_from_slice(s);
    } else {
        push_exponential(line, s);
    }
}

/// Whether `v` lies exactly halfway between the digits zmij printed (`s`) and the next
/// decimal with as many digits, i.e. `v = (2D + 1) * 10^k / 2` for the printed significand
/// `D` (trailing zeros removed) times `10^k`. Writing `v = m * 2^b` with `m` odd that is
/// `b = k - 1` and `m * 5^-k = (2D + 1) * 5^k` (the negative powers only): since
/// `m < 2^53` and `2D + 1 < 2^58`, only `-26 <= b <= 22` can tie, which the few-bits check
/// rules out for almost every recorded value before anything is parsed.
#[inline]
fn is_tie(v: f64, s: &[u8]) -> bool {
    let bits = v.to_bits();
    let raw_exp = ((bits >> 52) & 0x7ff) as i32;
    let mantissa = bits & ((1 << 52) - 1);
    let (m, e) = if raw_exp == 0 {
        (mantissa, -1074)
    } else {
        (mantissa | (1 << 52), raw_exp - 1075)
    };
    if m == 0 {
        return false;
    }
    let b = m.trailing_zeros() as i32 + e;
    if !(-26..=22).contains(&b) {
        return false;
    }
    is_tie_slow(m >> m.trailing_zeros(), b, s)
}

#[cold]
fn is_tie_slow(m_odd: u64, b: i32, s: &[u8]) -> bool {
    let mut d: u64 = 0;
    let mut fraction_digits = 0i32;
    let mut point = false;
    let mut exponent = 0i32;
    for (i, &c) in s.iter().enumerate() {
        match c {
            b'0'..=b'9' => {
                d = d * 10 + u64::from(c - b'0');
                fraction_digits += i32::from(point);
            }
            b'.' => point = true,
            b'e' => {
                let text = std::str::from_utf8(&s[i + 1..]).unwrap_or("0");
                exponent = text.trim_start_matches('+').parse().unwrap_or(0);
                break;
            }
            _ => {}
        }
    }
    if d == 0 {
        return false;
    }
    let mut k = exponent - fraction_digits;
    while d.is_multiple_of(10) {
        d /= 10;
        k += 1;
    }
    if b != k - 1 || !(-27..=27).contains(&k) {
        return false;
    }
    let pow5 = |n: i32| 5u128.pow(n.max(0) as u32);
    u128::from(m_odd) * pow5(-k) == (2 * u128::from(d) + 1) * pow5(k)
}

/// Rewrites zmij's output for `|v| < 1e-4` or `|v| >= 1e16` (`d.ddde+XX`, `d.ddde-XX`, or
/// `0.0000ddd` for `1e-5 <= |v| < 1e-4`) into std's `d.ddde-X` form.
#[cold]
fn push_exponential(line: &mut Vec<u8>, s: &[u8]) {
    let (sign, body) = match s.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, s),
    };
    // The significant digits (without the point) and the decimal exponent of the first one.
    let mut digits = [0u8; 24];
    let mut n = 0;
    let exponent: i32 = match body.iter().position(|&c| c == b'e') {
        Some(e) => {
            for &c in body[..e].iter().filter(|c| c.is_ascii_digit()) {
                digits[n] = c;
                n += 1;
            }
            let text = std::str::from_utf8(&body[e + 1..]).unwrap_or("0");
            text.trim_start_matches('+').parse().unwrap_or(0)
        }
        None => {
            // 0.000...ddd: the exponent is minus the count of zeros before the first digit.
            let frac = body
                .iter()
                .position(|&c| c == b'.')
                .map_or(body.len(), |p| p + 1);
            let first = body[frac..].iter().position(|&c| c != b'0').unwrap_or(0);
            for &c in &body[frac + first..] {
                digits[n] = c;
                n += 1;
            }
            -(first as i32) - 1
        }
    };
    while n > 1 && digits[n - 1] == b'0' {
        n -= 1;
    }
    if sign {
        line.push(b'-');
    }
    line.push(digits[0]);
    if n > 1 {
        line.push(b'.');
        line.extend_from_slice(&digits[1..n]);
    }
    line.push(b'e');
    let mut itoa = [0u8; 8];
    let mut e = exponent.unsigned_abs();
    let mut i = itoa.len();
    loop {
        i -= 1;
        itoa[i] = b'0' + (e % 10) as u8;
        e /= 10;
        if e == 0 {
            break;
        }
    }
    if exponent < 0 {
        line.push(b'-');
    }
    line.extend_from_slice(&itoa[i..]);
}

/// A header field, quoted when it contains a comma or quote (names like `k[0]` do not).
fn write_field(out: &mut impl Write, field: &str) -> io::Result<()> {
    if field.contains([',', '"', '\n']) {
        write!(out, "\"{}\"", field.replace('"', "\"\""))
    } else {
        out.write_all(field.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texts_are_quoted_fields() {
        let mut out = Vec::new();
        {
            let mut r = Recorder::new(&mut out, &["a.s".into(), "a.x".into()], 0.5).unwrap();
            let cells = [Cell::Text("say \"hi\", then\nstop"), Cell::Number(2.0)];
            r.row_cells(0.5, cells.into_iter()).unwrap();
            r.row_cells(1.0, [Cell::Text(""), Cell::Number(3.0)].into_iter())
                .unwrap();
            r.flush().unwrap();
        }
        let text = String::from_utf8(out).unwrap();
        assert_eq!(
            text,
            "time,a.s,a.x\n0.5,\"say \"\"hi\"\", then\nstop\",2.0\n1.0,\"\",3.0\n"
        );
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
        assert_eq!(&rows[0][1], "say \"hi\", then\nstop");
        assert_eq!(&rows[1][1], "");
    }

    #[test]
    fn wide_integers_are_exact_and_binaries_hex() {
        let mut out = Vec::new();
        let columns = ["a.i".to_owned(), "a.u".to_owned(), "a.b".to_owned()];
        let recorded = {
            let mut r = Recorder::new(&mut out, &columns, 1.0)
                .unwrap()
                .capturing(&columns, 1);
            let cells = [
                Cell::Int(i64::MIN),
                Cell::UInt(u64::MAX),
                Cell::Bytes(b"fo\x00\xff"),
            ];
            r.row_cells(1.0, cells.into_iter()).unwrap();
            r.flush().unwrap();
            r.take_recorded().unwrap()
        };
        let text = String::from_utf8(out).unwrap();
        assert_eq!(
            text,
            "time,a.i,a.u,a.b\n1.0,-9223372036854775808,18446744073709551615,\"666f00ff\"\n"
        );
        assert_eq!(recorded.columns[1], [i64::MIN as f64]);
        assert!(recorded.columns[3][0].is_nan());
        assert_eq!(recorded.text_column.as_deref(), Some("a.b"));
    }

    #[test]
    fn rows_print_clean_times_and_round_trip_values() {
        let mut buf = Vec::new();
        {
            let mut r = Recorder::new(&mut buf, &["a.x".to_string()], 0.1).unwrap();
            r.row(3.0 * 0.1, [1.0 / 3.0].into_iter()).unwrap();
            r.flush().unwrap();
        }
        let text = String::from_utf8(buf).unwrap();
        assert_eq!(text, "time,a.x\n0.3,0.3333333333333333\n");
    }

    #[test]
    fn the_rows_kept_are_the_csvs_numbers_to_the_bit() {
        let columns = ["a.x".to_string(), "a.s".to_string(), "b.y".to_string()];
        let values = [
            0.1 + 0.2,
            -0.0,
            1e-300,
            f64::MAX,
            233_115_890_514_796.0 + 0.125,
            -7.5e-7,
        ];
        let mut buf = Vec::new();
        let recorded = {
            let mut r = Recorder::new(&mut buf, &columns, 1e-3)
                .unwrap()
                .capturing(&columns, 64);
            for (n, v) in values.iter().enumerate() {
                let cells = [Cell::Number(*v), Cell::Text("a, \"b\""), Cell::Number(-v)];
                r.row_cells(n as f64 * 1e-3, cells.into_iter()).unwrap();
            }
            r.flush().unwrap();
            r.take_recorded().unwrap()
        };
        assert_eq!(recorded.names, ["time", "a.x", "a.s", "b.y"]);
        assert_eq!(recorded.text_column.as_deref(), Some("a.s"));
        let text = String::from_utf8(buf).unwrap();
        let mut csv = csv::Reader::from_reader(text.as_bytes());
        let mut rows = 0;
        for (n, record) in csv.records().enumerate() {
            let record = record.unwrap();
            for (column, field) in [0, 1, 3].map(|c| (c, &record[c])) {
                let read: f64 = field.parse().unwrap();
                assert_eq!(
                    read.to_bits(),
                    recorded.columns[column][n].to_bits(),
                    "{field}"
                );
            }
            assert!(recorded.columns[2][n].is_nan());
            rows += 1;
        }
        assert_eq!(rows, values.len());
        assert!(recorded.columns.iter().all(|c| c.len() == rows));
        // Every column had its room from the start (none grew by copying).
        assert!(recorded.columns.iter().all(|c| c.capacity() >= 64));
    }

    /// A disk that fills after `room` bytes: it takes what fits, then fails.
    struct Full {
        taken: Vec<u8>,
        room: usize,
    }

    impl Write for Full {
        fn write(&mut self, b: &[u8]) -> io::Result<usize> {
            let n = b.len().min(self.room - self.taken.len());
            if n == 0 {
                return Err(io::Error::new(io::ErrorKind::StorageFull, "no space left"));
            }
            self.taken.extend_from_slice(&b[..n]);
            Ok(n)
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn on_a_full_disk_the_rows_written_are_the_complete_rows_on_it() {
        // 200 kB of room: the buffer (64 KiB) has passed several times when the disk fills.
        let mut r = Recorder::new(
            Full {
                taken: Vec::new(),
                room: 200_000,
            },
            &["a".to_owned(), "b".to_owned()],
            1e-3,
        )
        .unwrap();
        let mut given = 0;
        let failed = (0..100_000).find_map(|k| {
            given = k;
            r.row(
                k as f64 * 1e-3,
                [k as f64 / 7.0, 1.0 / (k as f64 + 3.0)].into_iter(),
            )
            .err()
        });
        assert!(failed.is_some(), "the disk filled");
        let _ = r.flush();
        let written = r.rows_written();
        let taken = &r.out.get_ref().inner.taken;
        let complete = taken.iter().filter(|&&b| b == b'\n').count() as u64 - 1;
        assert_eq!(
            written,
            complete,
            "given {given}, {} bytes on the disk",
            taken.len()
        );
        assert!(
            written < r.rows(),
            "the buffer held rows that never reached it"
        );
        assert_ne!(
            taken.last(),
            Some(&b'\n'),
            "the last row on it is cut short"
        );
    }

    /// Counts the flushes that reach the writer under the recorder's buffer.
    struct Flushes<'a>(&'a std::cell::Cell<usize>);

    impl Write for Flushes<'_> {
        fn write(&mut self, b: &[u8]) -> io::Result<usize> {
            Ok(b.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            self.0.set(self.0.get() + 1);
            Ok(())
        }
    }

    /// Slow rows (20 ms each) are still flushed within the interval plus about one row: the
    /// clock is read every row when rows are slower than the check period.
    #[test]
    fn slow_rows_are_flushed_within_the_interval() {
        let count = std::cell::Cell::new(0);
        let mut r = Recorder::new(Flushes(&count), &["a.x".to_string()], 0.1).unwrap();
        let header = count.get();
        let started = Instant::now();
        while count.get() == header {
            std::thread::sleep(Duration::from_millis(20));
            r.row(0.0, [1.0].into_iter()).unwrap();
            assert!(
                started.elapsed() < FLUSH_INTERVAL * 3,
                "no flush after {} rows",
                r.rows()
            );
        }
        assert!(started.elapsed() >= FLUSH_INTERVAL);
    }

    /// Fast rows read the clock only every few thousand rows.
    #[test]
    fn fast_rows_read_the_clock_rarely() {
        let count = std::cell::Cell::new(0);
        let mut r = Recorder::new(Flushes(&count), &["a.x".to_string()], 0.1).unwrap();
        for _ in 0..10 {
            r.row(0.0, [1.0].into_iter()).unwrap();
        }
        assert!(r.next_check_row > r.rows() + 1, "next {}", r.next_check_row);
    }

    /// `push_f64` must print what `{:?}` printed before (the CSV bytes are unchanged), and that
    /// must parse back to the same bits.
    fn check(v: f64) {
        let mut line = Vec::new();
        push_f64(&mut line, v);
        let text = std::str::from_utf8(&line).unwrap();
        assert_eq!(text, format!("{v:?}"), "bits {:#018x}", v.to_bits());
        let back: f64 = text.parse().unwrap();
        if v.is_nan() {
            assert!(back.is_nan());
        } else {
            assert_eq!(back.to_bits(), v.to_bits(), "{text}");
        }
    }

    #[test]
    fn numbers_print_as_std_debug_and_round_trip() {
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-7,
            -1e-7,
            1e22,
            1e23,
            1e15,
            1e16,
            9_999_999_999_999_998.0,
            1e-4,
            1e-5,
            9.999_999_999_999_999e-5,
            0.000_123_4,
            1.5e-5,
            2.5e16,
            123_456_789.0,
            4_503_599_627_370_496.5,
            9_007_199_254_740_993.0,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            f64::EPSILON,
            5e-324,
            -5e-324,
            2.225_073_858_507_201e-308,
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1.0 / 3.0,
            0.30000000000000004,
        ];
        for v in special {
            check(v);
            if v.is_finite() {
                check(v.next_up());
                check(v.next_down());
            }
        }
        // Halfway cases: few fractional bits at 17 digits, large integers.
        for i in 0..20_000u64 {
            let base = 233_115_890_514_796.0 + i as f64;
            for f in [0.125, 0.375, 0.625, 0.875, 0.25, 0.5, 0.0625, 0.03125] {
                check(base + f);
                check(base * 8.0 + f);
                check(-(base * 64.0 + f));
            }
            check((i * 2 + (1 << 54)) as f64);
            check(((i << 20) + (1 << 60)) as f64);
            check(i as f64 * 2f64.powi(70));
            check(i as f64 * 2f64.powi(-20) + 1e9);
        }
        for i in -1000..=1000 {
            check(f64::from(i));
            check(f64::from(i) * 1e-3);
        }
        for e in -325..=309 {
            let p: f64 = format!("1e{e}").parse().unwrap();
            for v in [p, p.next_up(), p.next_down(), 1.5 * p, 9.87654321 * p] {
                check(v);
                check(-v);
            }
        }
        // Random bit patterns (every exponent, subnormals included), random values of
        // common magnitudes, and ramps like the ones a simulation records.
        let mut x = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        for _ in 0..300_000 {
            check(f64::from_bits(next()));
            check(f64::from_bits(next() & 0x800f_ffff_ffff_ffff)); // subnormal
            let unit = (next() >> 11) as f64 / (1u64 << 53) as f64;
            check(unit);
            check(unit * 1e-4);
            check((next() % 100_000) as f64 * 1e-3);
        }
    }

    #[test]
    fn time_column_keeps_the_step_digits() {
        let mut buf = Vec::new();
        {
            let mut r = Recorder::new(&mut buf, &[], 1e-3).unwrap();
            for n in [0u32, 1, 3, 7, 1000, 123_457] {
                r.row(f64::from(n) * 1e-3, std::iter::empty()).unwrap();
            }
            r.row(
                f64::NAN,
                [f64::INFINITY, f64::NEG_INFINITY, -0.0].into_iter(),
            )
            .unwrap();
            r.flush().unwrap();
        }
        let text = String::from_utf8(buf).unwrap();
        assert_eq!(
            text,
            "time\n0.0\n0.001\n0.003\n0.007\n1.0\n123.457\nNaN,inf,-inf,-0.0\n"
        );
    }
}
