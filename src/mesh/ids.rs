//! Checked vertex and triangle ids.
//!
//! # Design
//!
//! Every sink in [`crate::mesh`] and every mesh format soller writes (binary STL's triangle
//! count, glTF's u32 index accessor) addresses vertices and triangles with 32 bits, while the
//! generators count in u64 (a 10⁵ × 10⁵ plate has more than 2³² vertices). [`VertexId`] and
//! [`TriangleId`] are the only way from a u64 count to a u32 id: their constructors refuse a
//! value past `u32::MAX` with [`MeshError::IdOverflow`], so a hot loop that builds ids
//! through them cannot wrap silently the way an `as u32` cast does. The check is one
//! compare per id; [`VertexId::get`] hands the plain u32 to
//! [`MeshSink`](super::MeshSink), whose signature stays u32.

use super::MeshError;

/// A vertex id that fits the u32 indices of every sink and format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct VertexId(u32);

/// A triangle index that fits u32.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct TriangleId(u32);

macro_rules! checked_id {
    ($t:ident, $kind:literal) => {
        impl $t {
            /// The id `value`, or [`MeshError::IdOverflow`] when it is past `u32::MAX`.
            #[inline]
            pub fn new(value: u64) -> Result<Self, MeshError> {
                match u32::try_from(value) {
                    Ok(v) => Ok($t(v)),
                    Err(_) => Err(MeshError::IdOverflow { kind: $kind, value }),
                }
            }

            /// The id as the u32 the sinks take.
            #[inline]
            pub fn get(self) -> u32 {
                self.0
            }

            /// The id as an index into a table.
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }

            /// This id plus `n`, checked.
            #[inline]
            pub fn offset(self, n: u64) -> Result<Self, MeshError> {
                Self::new(u64::from(self.0) + n)
            }
        }

        impl From<u32> for $t {
            fn from(v: u32) -> Self {
                $t(v)
            }
        }

        impl From<$t> for u32 {
            fn from(v: $t) -> u32 {
                v.0
            }
        }
    };
}

checked_id!(VertexId, "vertex");
checked_id!(TriangleId, "triangle");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_up_to_u32_max_are_accepted() {
        assert_eq!(VertexId::new(0).unwrap().get(), 0);
        assert_eq!(VertexId::new(u64::from(u32::MAX)).unwrap().get(), u32::MAX);
        assert_eq!(TriangleId::new(7).unwrap().index(), 7);
        assert_eq!(VertexId::from(5).offset(3).unwrap().get(), 8);
    }

    #[test]
    fn ids_past_u32_max_are_refused_with_the_value() {
        let v = u64::from(u32::MAX) + 1;
        match VertexId::new(v) {
            Err(MeshError::IdOverflow { kind, value }) => {
                assert_eq!((kind, value), ("vertex", v));
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            TriangleId::new(u64::MAX),
            Err(MeshError::IdOverflow {
                kind: "triangle",
                value: u64::MAX
            })
        ));
        assert!(VertexId::from(u32::MAX).offset(1).is_err());
        let e = VertexId::new(v).unwrap_err().to_string();
        assert!(e.contains("4294967296") && e.contains("4294967295"), "{e}");
    }
}
