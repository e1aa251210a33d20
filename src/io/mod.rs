//! File formats, one module per format: the writers that turn a mesh or a plate into bytes
//! and the readers that turn other tools' files back into meshes.
//!
//! Every writer takes an [`std::io::Write`] (or what its streaming needs, such as the two
//! handles of [`glb::GlbWriter`]) and never creates, stages or renames files: the build's
//! staging step owns the files. Mesh writers are [`crate::mesh::MeshSink`]s, so geometry
//! streams into them without building a mesh in memory.

pub mod gds;
pub mod glb;
pub mod gwl;
pub mod hash;
pub mod kind;
pub mod lc_cut;
pub mod obj;
pub mod ply;
pub mod radon_svg;
pub mod step;
pub mod stl;
pub mod stl_check;
pub mod threemf;
pub mod xml;
