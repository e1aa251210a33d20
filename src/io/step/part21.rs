//! ISO 10303-21 (Part 21) text: how reals, points and lists are spelled, the streaming
//! entity writer with sequential ids, and the header and trailer every soller STEP file
//! shares (AP214 product structure, millimetre context, shell → solid → representation).
//!
//! Reals are the shortest representation that reads back to the same f64, always with a
//! decimal point and an upper-case exponent, so STEP vertices coincide with mesh vertices.
//! Long lists are broken every `REFS_PER_LINE` (16) references (end of line is insignificant in
//! Part 21 outside strings). The header carries no time stamp: the same solid gives the
//! same bytes.

use std::fmt;
use std::io::Write;

use super::{SCHEMA, StepError};
use crate::io::hash::HashingWriter;

/// References per line in long lists.
pub(crate) const REFS_PER_LINE: usize = 16;

/// A REAL in Part 21 syntax: shortest round-trip digits, always a decimal point, upper-case
/// exponent (`1.5`, `-0.25`, `1.E-07` style).
pub(crate) struct Real(pub f64);

impl fmt::Display for Real {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        /// Copies Rust's `{:?}` digits, adding the `.` Part 21 needs before an exponent.
        struct DotBeforeExponent<'a, 'b> {
            f: &'a mut fmt::Formatter<'b>,
            dot: bool,
        }
        impl fmt::Write for DotBeforeExponent<'_, '_> {
            fn write_str(&mut self, s: &str) -> fmt::Result {
                for part in s.split_inclusive(['.', 'e']) {
                    if let Some(head) = part.strip_suffix('e') {
                        self.f.write_str(head)?;
                        if !self.dot {
                            self.f.write_str(".")?;
                            self.dot = true;
                        }
                        self.f.write_str("E")?;
                    } else {
                        self.dot |= part.ends_with('.');
                        self.f.write_str(part)?;
                    }
                }
                Ok(())
            }
        }
        let v = if self.0 == 0.0 { 0.0 } else { self.0 };
        let mut a = DotBeforeExponent { f, dot: false };
        fmt::write(&mut a, format_args!("{v:?}"))
    }
}

/// The coordinate list of a `CARTESIAN_POINT` or the ratios of a `DIRECTION`: `(x,y,z)`.
pub(crate) struct Coordinates(pub [f64; 3]);

impl fmt::Display for Coordinates {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [x, y, z] = self.0;
        write!(f, "({},{},{})", Real(x), Real(y), Real(z))
    }
}

/// A Part 21 LOGICAL/BOOLEAN: `.T.` or `.F.`.
pub(crate) fn logical(v: bool) -> &'static str {
    if v { ".T." } else { ".F." }
}

/// A Part 21 string body: printable ASCII only (others become `_`), `'` doubled.
pub(crate) fn string_body(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii() && !c.is_ascii_control() {
                c
            } else {
                '_'
            }
        })
        .collect::<String>()
        .replace('\'', "''")
}

/// The streaming Part 21 writer: sequential entity ids, hashing the bytes on the way out.
pub(crate) struct Part21Writer<W: Write> {
    pub(crate) out: HashingWriter<W>,
    /// The id the next entity gets.
    pub(crate) next_id: u64,
    /// The file, for I/O messages.
    path: String,
}

impl<W: Write> Part21Writer<W> {
    pub(crate) fn new(out: W, path: &str) -> Self {
        Part21Writer {
            out: HashingWriter::new(out),
            next_id: 1,
            path: path.to_string(),
        }
    }

    fn io(&self) -> impl FnOnce(std::io::Error) -> StepError + '_ {
        StepError::io(&self.path)
    }

    /// Writes `#id=<args>;` and returns the id.
    pub(crate) fn entity(&mut self, args: fmt::Arguments<'_>) -> Result<u64, StepError> {
        let id = self.next_id;
        self.next_id += 1;
        let r = write!(self.out, "#{id}=").and_then(|()| self.out.write_fmt(args));
        let r = r.and_then(|()| self.out.write_all(b";\n"));
        r.map_err(self.io())?;
        Ok(id)
    }

    /// Writes `#id=<head>(#a,#b,…)<tail>;` and returns the id.
    pub(crate) fn entity_with_list(
        &mut self,
        head: fmt::Arguments<'_>,
        ids: impl Iterator<Item = u64>,
        tail: &str,
    ) -> Result<u64, StepError> {
        let id = self.next_id;
        self.next_id += 1;
        let out = &mut self.out;
        let go = || -> std::io::Result<()> {
            write!(out, "#{id}=")?;
            out.write_fmt(head)?;
            out.write_all(b"(")?;
            for (n, r) in ids.enumerate() {
                match n {
                    0 => {}
                    n if n % REFS_PER_LINE == 0 => out.write_all(b",\n")?,
                    _ => out.write_all(b",")?,
                }
                write!(out, "#{r}")?;
            }
            out.write_all(b")")?;
            out.write_all(tail.as_bytes())?;
            out.write_all(b";\n")
        };
        let r = go();
        r.map_err(self.io())?;
        Ok(id)
    }

    /// Writes text outside any entity (header, section keywords).
    pub(crate) fn raw(&mut self, s: &str) -> Result<(), StepError> {
        let r = self.out.write_all(s.as_bytes());
        r.map_err(self.io())
    }

    pub(crate) fn point(&mut self, p: [f64; 3]) -> Result<u64, StepError> {
        self.entity(format_args!("CARTESIAN_POINT('',{})", Coordinates(p)))
    }

    pub(crate) fn direction(&mut self, d: [f64; 3]) -> Result<u64, StepError> {
        self.entity(format_args!("DIRECTION('',{})", Coordinates(d)))
    }

    pub(crate) fn oriented_edge(&mut self, edge: u64, same_sense: bool) -> Result<u64, StepError> {
        self.entity(format_args!(
            "ORIENTED_EDGE('',*,*,#{edge},{})",
            logical(same_sense)
        ))
    }
}

/// Ids of the entities every file shares, written by [`write_header`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct SharedIds {
    /// `PRODUCT_DEFINITION_SHAPE` of the collimator.
    pub(crate) product_shape: u64,
    /// `PRODUCT_DEFINITION` of the collimator.
    pub(crate) definition: u64,
    /// `PRODUCT_CONTEXT` and `PRODUCT_DEFINITION_CONTEXT` every product shares.
    pub(crate) product_contexts: (u64, u64),
    /// The geometric representation context (millimetres).
    pub(crate) context: u64,
    /// `AXIS2_PLACEMENT_3D` of the world frame.
    pub(crate) world: u64,
    /// `CARTESIAN_POINT` (0, 0, 0).
    pub(crate) origin: u64,
    /// `DIRECTION` +z.
    pub(crate) up: u64,
    /// `DIRECTION` −z.
    pub(crate) down: u64,
    /// `DIRECTION` +x.
    pub(crate) x_axis: u64,
    /// `VECTOR` +z of length 1.
    pub(crate) up_vector: u64,
}

/// Ids of one product's `PRODUCT_DEFINITION` and `PRODUCT_DEFINITION_SHAPE`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ProductIds {
    /// `PRODUCT_DEFINITION`.
    pub(crate) definition: u64,
    /// `PRODUCT_DEFINITION_SHAPE`.
    pub(crate) shape: u64,
}

/// Writes one product: `PRODUCT` (named `name`, described by `description`) →
/// `PRODUCT_DEFINITION_FORMATION` → `PRODUCT_DEFINITION` → `PRODUCT_DEFINITION_SHAPE`.
pub(crate) fn write_product<W: Write>(
    p: &mut Part21Writer<W>,
    (product_context, definition_context): (u64, u64),
    name: &str,
    description: &str,
) -> Result<ProductIds, StepError> {
    let (name, description) = (string_body(name), string_body(description));
    let product = p.entity(format_args!(
        "PRODUCT('{name}','{name}','{description}',(#{product_context}))"
    ))?;
    p.entity(format_args!(
        "PRODUCT_RELATED_PRODUCT_CATEGORY('part',$,(#{product}))"
    ))?;
    let formation = p.entity(format_args!(
        "PRODUCT_DEFINITION_FORMATION('','',#{product})"
    ))?;
    let definition = p.entity(format_args!(
        "PRODUCT_DEFINITION('design','',#{formation},#{definition_context})"
    ))?;
    let shape = p.entity(format_args!(
        "PRODUCT_DEFINITION_SHAPE('','',#{definition})"
    ))?;
    Ok(ProductIds { definition, shape })
}

/// Writes the header section, the AP214 product structure of the collimator (its
/// `PRODUCT`'s description is `product_description`) and the shared entities.
pub(crate) fn write_header<W: Write>(
    p: &mut Part21Writer<W>,
    description: &str,
    product_description: &str,
    file_name: &str,
) -> Result<SharedIds, StepError> {
    let generator = format!("soller {}", env!("CARGO_PKG_VERSION"));
    p.raw(&format!(
        "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('{}'),'2;1');\n\
         FILE_NAME('{}','',(''),(''),'{generator}','{generator}','');\n\
         FILE_SCHEMA(('{SCHEMA}'));\nENDSEC;\nDATA;\n",
        string_body(description),
        string_body(file_name),
    ))?;
    let app = p.entity(format_args!(
        "APPLICATION_CONTEXT('core data for automotive mechanical design processes')"
    ))?;
    p.entity(format_args!(
        "APPLICATION_PROTOCOL_DEFINITION('international standard','automotive_design',2000,#{app})"
    ))?;
    let product_context = p.entity(format_args!("PRODUCT_CONTEXT('',#{app},'mechanical')"))?;
    let definition_context = p.entity(format_args!(
        "PRODUCT_DEFINITION_CONTEXT('part definition',#{app},'design')"
    ))?;
    let product_contexts = (product_context, definition_context);
    let collimator = write_product(p, product_contexts, "collimator", product_description)?;
    let mm = p.entity(format_args!(
        "(LENGTH_UNIT()NAMED_UNIT(*)SI_UNIT(.MILLI.,.METRE.))"
    ))?;
    let radian = p.entity(format_args!(
        "(NAMED_UNIT(*)PLANE_ANGLE_UNIT()SI_UNIT($,.RADIAN.))"
    ))?;
    let steradian = p.entity(format_args!(
        "(NAMED_UNIT(*)SI_UNIT($,.STERADIAN.)SOLID_ANGLE_UNIT())"
    ))?;
    let uncertainty = p.entity(format_args!(
        "UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-07),#{mm},'distance_accuracy_value',\
         'confusion accuracy')"
    ))?;
    let context = p.entity(format_args!(
        "(GEOMETRIC_REPRESENTATION_CONTEXT(3)GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT((#{uncertainty}))\
         GLOBAL_UNIT_ASSIGNED_CONTEXT((#{mm},#{radian},#{steradian}))\
         REPRESENTATION_CONTEXT('collimator','3D, lengths in millimetres'))"
    ))?;
    let origin = p.point([0.0, 0.0, 0.0])?;
    let up = p.direction([0.0, 0.0, 1.0])?;
    let down = p.direction([0.0, 0.0, -1.0])?;
    let x_axis = p.direction([1.0, 0.0, 0.0])?;
    let up_vector = p.entity(format_args!("VECTOR('',#{up},1.)"))?;
    let world = p.entity(format_args!(
        "AXIS2_PLACEMENT_3D('',#{origin},#{up},#{x_axis})"
    ))?;
    Ok(SharedIds {
        product_shape: collimator.shape,
        definition: collimator.definition,
        product_contexts,
        context,
        world,
        origin,
        up,
        down,
        x_axis,
        up_vector,
    })
}

/// Writes the shell, the solid and its representation named `name`; returns the
/// representation's id.
pub(crate) fn write_brep<W: Write>(
    p: &mut Part21Writer<W>,
    ids: &SharedIds,
    name: &str,
    faces: impl Iterator<Item = u64>,
) -> Result<u64, StepError> {
    let name = string_body(name);
    let shell = p.entity_with_list(format_args!("CLOSED_SHELL('',"), faces, ")")?;
    let solid = p.entity(format_args!("MANIFOLD_SOLID_BREP('{name}',#{shell})"))?;
    p.entity(format_args!(
        "ADVANCED_BREP_SHAPE_REPRESENTATION('{name}',(#{},#{solid}),#{})",
        ids.world, ids.context
    ))
}

/// Ties `representation` to the product and writes the trailer; returns the entity count.
pub(crate) fn write_tail<W: Write>(
    p: &mut Part21Writer<W>,
    ids: &SharedIds,
    representation: u64,
) -> Result<u64, StepError> {
    p.entity(format_args!(
        "SHAPE_DEFINITION_REPRESENTATION(#{},#{representation})",
        ids.product_shape
    ))?;
    p.raw("ENDSEC;\nEND-ISO-10303-21;\n")?;
    Ok(p.next_id - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(v: f64) -> String {
        Real(v).to_string()
    }

    #[test]
    fn reals_follow_part_21() {
        assert_eq!(text(1.0), "1.0");
        assert_eq!(text(-0.25), "-0.25");
        assert_eq!(text(1e-7), "1.E-7");
        assert_eq!(text(1.5e-7), "1.5E-7");
        assert_eq!(text(2e20), "2.E20");
        assert_eq!(text(-0.0), "0.0");
        // Shortest round trip: reads back to the same f64.
        for v in [0.1 + 0.2, 1.6 * 3.0, -123.456_789_012_345_68, 7.5e-3] {
            let s = text(v).replace(".E", "E");
            assert_eq!(s.parse::<f64>().unwrap(), v);
        }
    }

    #[test]
    fn strings_are_printable_ascii_with_quotes_doubled() {
        assert_eq!(string_body("a'b"), "a''b");
        assert_eq!(string_body("Söller\n"), "S_ller_");
    }
}
