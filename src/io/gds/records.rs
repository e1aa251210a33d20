//! The record-level streaming writer: `length · type · data` records with big-endian
//! integers and excess-64 base-16 reals, written one at a time into any `impl Write`.
//!
//! [`GdsPlan::write`] walks the resolved cells children first and emits BOUNDARY, SREF,
//! AREF and TEXT records; an array is split at [`MAX_AREF`] columns or rows and wherever the
//! accumulated rounding of its step would pass [`MAX_STEP_DRIFT_NM`]. Only one record is held
//! in memory.

use std::io::Write;

use super::cells::{Array, Poly, nm, to_i32};
use super::{GdsError, GdsPlan, GdsStats, LayerSpec, MAX_AREF, MAX_STEP_DRIFT_NM};
use crate::model::InputError;

pub(super) fn timestamp(epoch: Option<i64>) -> [i16; 6] {
    use chrono::{Datelike, Timelike};
    let t = chrono::DateTime::from_timestamp(epoch.unwrap_or(0), 0)
        .unwrap_or(chrono::DateTime::UNIX_EPOCH);
    let c = |v: u32| i16::try_from(v).unwrap_or(0);
    [
        i16::try_from(t.year()).unwrap_or(1970),
        c(t.month()),
        c(t.day()),
        c(t.hour()),
        c(t.minute()),
        c(t.second()),
    ]
}

/// A string record's payload: ASCII, padded with NUL to an even length.
fn pad(s: &str) -> Vec<u8> {
    let mut v = s.as_bytes().to_vec();
    if v.len() % 2 == 1 {
        v.push(0);
    }
    v
}

/// GDSII 8-byte real: sign, excess-64 base-16 exponent, 56-bit mantissa.
pub fn real8(x: f64) -> [u8; 8] {
    if x == 0.0 || !x.is_finite() {
        return [0; 8];
    }
    let sign = if x < 0.0 { 0x80u8 } else { 0 };
    let mut m = x.abs();
    let mut e: i32 = 64;
    while m >= 1.0 {
        m /= 16.0;
        e += 1;
    }
    while m < 1.0 / 16.0 {
        m *= 16.0;
        e -= 1;
    }
    let mant = (m * 2f64.powi(56)).round() as u64;
    let mut out = [0u8; 8];
    out[0] = sign | (e.clamp(0, 127) as u8);
    out[1..].copy_from_slice(&mant.to_be_bytes()[1..]);
    out
}

/// Decodes a GDSII 8-byte real (for tests and readers).
pub fn real8_value(b: [u8; 8]) -> f64 {
    let sign = if b[0] & 0x80 != 0 { -1.0 } else { 1.0 };
    let e = i32::from(b[0] & 0x7f) - 64;
    let mut m = [0u8; 8];
    m[1..].copy_from_slice(&b[1..]);
    sign * u64::from_be_bytes(m) as f64 / 2f64.powi(56) * 16f64.powi(e)
}

struct Records<W: Write> {
    out: W,
    bytes: u64,
    buf: Vec<u8>,
}

impl<W: Write> Records<W> {
    fn rec(&mut self, kind: u16, data: &[u8]) -> std::io::Result<()> {
        let len = u16::try_from(4 + data.len())
            .map_err(|_| std::io::Error::other("GDSII record longer than 65535 bytes"))?;
        self.buf.clear();
        self.buf.extend_from_slice(&len.to_be_bytes());
        self.buf.extend_from_slice(&kind.to_be_bytes());
        self.buf.extend_from_slice(data);
        self.out.write_all(&self.buf)?;
        self.bytes += self.buf.len() as u64;
        Ok(())
    }

    fn xy(&mut self, pts: &[[i32; 2]]) -> std::io::Result<()> {
        let mut d = Vec::with_capacity(8 * pts.len());
        for p in pts {
            d.extend_from_slice(&p[0].to_be_bytes());
            d.extend_from_slice(&p[1].to_be_bytes());
        }
        self.rec(0x1003, &d)
    }

    fn layer(&mut self, l: LayerSpec, datatype_kind: u16) -> std::io::Result<()> {
        self.rec(0x0D02, &l.layer.to_be_bytes())?;
        self.rec(datatype_kind, &l.datatype.to_be_bytes())
    }

    fn boundary(&mut self, p: &Poly) -> std::io::Result<()> {
        self.rec(0x0800, &[])?;
        self.layer(p.layer, 0x0E02)?;
        let mut pts = p.pts.clone();
        pts.push(p.pts[0]);
        self.xy(&pts)?;
        self.rec(0x1100, &[])
    }

    /// Writes an array as AREFs (split at [`MAX_AREF`] and at the step-drift bound) or an
    /// SREF for a single instance. Returns (arefs, srefs).
    fn array(&mut self, name: &str, a: &Array) -> Result<(u64, u64), GdsError> {
        let limit = |step: f64| -> (i64, u64) {
            let s = nm(step);
            let q = s.round();
            let drift = (s - q).abs();
            let n = if drift > 0.0 {
                ((MAX_STEP_DRIFT_NM / drift).floor() as u64).clamp(1, MAX_AREF)
            } else {
                MAX_AREF
            };
            (q as i64, n)
        };
        let (cs, max_c) = limit(a.col_step);
        let (rs, max_r) = limit(a.row_step);
        let (mut arefs, mut srefs) = (0, 0);
        let sname = pad(name);
        let mut r0 = 0;
        while r0 < a.rows {
            let nr = (a.rows - r0).min(max_r);
            let mut c0 = 0;
            while c0 < a.cols {
                let nc = (a.cols - c0).min(max_c);
                let ox = a.origin[0] + c0 as f64 * a.col_step;
                let oy = a.origin[1] + r0 as f64 * a.row_step;
                let o = [
                    to_i32("collimator.outline", ox)?,
                    to_i32("collimator.outline", oy)?,
                ];
                let fit = |v: i64| {
                    i32::try_from(v).map_err(|_| {
                        InputError::new(
                            "collimator.outline",
                            format!("{v} nm"),
                            "an array corner does not fit the GDSII i32 coordinates",
                        )
                    })
                };
                if nc == 1 && nr == 1 {
                    self.rec(0x0A00, &[])?; // SREF
                    self.rec(0x1206, &sname)?;
                    self.xy(&[o])?;
                    self.rec(0x1100, &[])?;
                    srefs += 1;
                } else {
                    let p2 = [fit(i64::from(o[0]) + nc as i64 * cs)?, o[1]];
                    let p3 = [o[0], fit(i64::from(o[1]) + nr as i64 * rs)?];
                    self.rec(0x0B00, &[])?; // AREF
                    self.rec(0x1206, &sname)?;
                    let mut cr = (nc as i16).to_be_bytes().to_vec();
                    cr.extend_from_slice(&(nr as i16).to_be_bytes());
                    self.rec(0x1302, &cr)?; // COLROW
                    self.xy(&[o, p2, p3])?;
                    self.rec(0x1100, &[])?;
                    arefs += 1;
                }
                c0 += nc;
            }
            r0 += nr;
        }
        Ok((arefs, srefs))
    }

    fn text(&mut self, s: &str, at: [i32; 2], size_um: f64, l: LayerSpec) -> std::io::Result<()> {
        self.rec(0x0C00, &[])?; // TEXT
        self.layer(l, 0x1602)?; // TEXTTYPE
        self.rec(0x1701, &0x0005u16.to_be_bytes())?; // PRESENTATION: middle, centre
        self.rec(0x1A01, &0u16.to_be_bytes())?; // STRANS
        self.rec(0x1B05, &real8(size_um))?; // MAG
        self.xy(&[at])?;
        let mut t = s.as_bytes().to_vec();
        t.truncate(512);
        if t.len() % 2 == 1 {
            t.push(0);
        }
        self.rec(0x1906, &t)?; // STRING
        self.rec(0x1100, &[])
    }
}

impl GdsPlan {
    /// Streams the library into `out`.
    pub fn write<W: Write>(&self, out: W) -> Result<GdsStats, GdsError> {
        let mut w = Records {
            out,
            bytes: 0,
            buf: Vec::with_capacity(64),
        };
        let mut stats = GdsStats {
            holes: self.holes,
            ..GdsStats::default()
        };
        w.rec(0x0002, &600i16.to_be_bytes())?; // HEADER, release 6
        let mut t = Vec::new();
        for _ in 0..2 {
            for v in self.timestamp {
                t.extend_from_slice(&v.to_be_bytes());
            }
        }
        w.rec(0x0102, &t)?; // BGNLIB
        w.rec(0x0206, &pad(&self.libname))?; // LIBNAME
        let mut u = real8(1e-3).to_vec();
        u.extend_from_slice(&real8(1e-9));
        w.rec(0x0305, &u)?; // UNITS
        let last = self.cells.len() - 1;
        for (ci, cell) in self.cells.iter().enumerate() {
            if cell.polys.is_empty() && cell.arrays.is_empty() && ci != last {
                continue;
            }
            stats.cells += 1;
            w.rec(0x0502, &t)?; // BGNSTR
            w.rec(0x0606, &pad(&cell.name))?; // STRNAME
            for p in &cell.polys {
                w.boundary(p)?;
                stats.polygons += 1;
            }
            for a in &cell.arrays {
                let name = &self.cells[a.cell].name;
                let (arefs, srefs) = w.array(name, a)?;
                stats.arefs += arefs;
                stats.srefs += srefs;
            }
            if ci == last {
                let (text, at, size, layer) = &self.label;
                w.text(text, *at, *size, *layer)?;
            }
            w.rec(0x0700, &[])?; // ENDSTR
        }
        w.rec(0x0400, &[])?; // ENDLIB
        w.out.flush()?;
        stats.bytes = w.bytes;
        Ok(stats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn real8_round_trips_the_units() {
        for x in [1e-3, 1e-9, 1.0, 0.5, 123.456, -2.25, 1e-12] {
            let v = real8_value(real8(x));
            assert!((v - x).abs() <= 1e-15 * x.abs(), "{x} -> {v}");
        }
        // 1e-3 in GDSII real: exponent 0x3E (16^-2), mantissa 0.256 × 2^56.
        assert_eq!(real8(1e-3)[0], 0x3E);
        assert_eq!(real8(1.0), [0x41, 0x10, 0, 0, 0, 0, 0, 0]);
    }
}
