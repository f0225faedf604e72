//! Triangle-mesh walls: STL input and output, parametric shapes, and sphere contacts that behave as
//! on the analytic surface.
//!
//! A mesh ([`TriMesh`]) is kept in its body frame with welded vertices, face normals, edge and vertex
//! adjacency ([`Topology`]) and a uniform search grid ([`TriangleGrid`]). A moving wall changes only
//! its [`Pose`]; [`sphere_contacts`] moves the sphere centre into the body frame, finds the
//! candidate triangles in constant time, takes each one's closest point (Ericson's regions,
//! [`closest_point_on_triangle`]) and filters the results by feature so that a sphere rolling over
//! a flat triangulated plate feels exactly the plane contact over faces, shared edges and shared
//! vertices alike, while convex edges and corners give one edge or vertex contact and concave
//! corners one contact per face. The rule and its sources are documented in [`contact`].
//!
//! Files: [`triangle`] (closest point on a triangle and the feature it lies on); [`trimesh`],
//! [`weld`] and [`topology`] (the mesh, vertex welding, adjacency); [`grid`] and [`aabb`] (the
//! triangle search grid, bounding boxes); [`pose`] (rigid placement of a wall); [`contact`]
//! (sphere–mesh contacts); [`stl`] (ASCII and binary STL); [`generate`] (plates, fans, open
//! cylinders, boxes, a rotary blade); [`error`] ([`MeshError`]).

pub mod aabb;
pub mod contact;
pub mod error;
pub mod generate;
pub mod grid;
pub mod pose;
pub mod stl;
pub mod topology;
pub mod triangle;
pub mod trimesh;
pub mod weld;

pub use aabb::Aabb;
pub use contact::{ContactScratch, MeshContact, MeshFeature, sphere_contacts, sphere_contacts_into};
pub use error::MeshError;
pub use generate::{BladeSpec, Facing, blade, cuboid, cylinder, fan, plate};
pub use grid::TriangleGrid;
pub use pose::Pose;
pub use stl::StlFormat;
pub use topology::Topology;
pub use triangle::{ClosestPoint, Feature, closest_point_on_triangle};
pub use trimesh::{FEATURE_RELATIVE_TOLERANCE, TriMesh};
pub use weld::DEFAULT_RELATIVE_WELD_TOLERANCE;
