//! Surface grids: every model edge discretised once in the metric of the sizing field (so faces
//! that share an edge share its nodes: watertight by construction), then every face triangulated
//! by an advancing front on the surface, faces in parallel.
//!
//! * [`edges`] — 1-D discretisation: segments of metric length ≈ 1 along each edge.
//! * [`front`] — the advancing front of one face, in local tangent-plane charts; what it
//!   cannot close, `ears` cuts in the parameter plane.
//! * [`improve`] — smoothing on the surface and edge swaps.
//! * [`covered`] — the area of the surface a face's triangles cover, the check of its trims.
//!
//! [`mesh()`] is the whole stage: model + sizing field → [`mesh::SurfaceMesh`], with every
//! threshold in [`SurfaceOptions`] ([`front::FrontOptions`], [`improve::ImproveOptions`]);
//! [`remesh_face`] triangulates one face again after its boundary nodes moved.
//!
//! The front works in model space with local charts (the tangent plane at each base edge)
//! rather than in (u, v): poles, seams and stretched parameterisations then need no special
//! case — new points are placed in the tangent plane and projected on the surface, and a seam
//! is just a pair of opposite boundary edges that cancel (Netgen's surface meshing works this
//! way).
#![warn(missing_docs)]

pub mod covered;
mod ears;
pub mod edges;
pub mod front;
pub mod improve;

use geometry::Model;
use mesh::surface::Tag;
use mesh::SurfaceMesh;
use rayon::prelude::*;
use sizing::SizingField;

/// Why a surface grid could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SurfaceError {
    /// The front of a face could not be closed.
    #[error("face {face}: the advancing front stopped with {open} edges left near ({x:.6e}, {y:.6e}, {z:.6e})")]
    Stuck {
        /// 1-based face.
        face: usize,
        /// Front edges left.
        open: usize,
        /// Where.
        x: f64,
        /// Where.
        y: f64,
        /// Where.
        z: f64,
    },
    /// The sizing field asks for more triangles than the limit allows.
    #[error("the sizing field asks for more triangles than the limit allows: {place}")]
    TooLarge {
        /// Where the budget ran out.
        place: String,
    },
    /// The model cannot be meshed (an open loop, a degenerate face…).
    #[error("face {face}: {message}")]
    Geometry {
        /// 1-based face.
        face: usize,
        /// What is wrong.
        message: String,
    },
}

/// Counts per face.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FaceReport {
    /// Triangles on the face.
    pub triangles: usize,
    /// Nodes created inside the face.
    pub interior_nodes: usize,
    /// Edge swaps made by the improvement's rounds ([`improve::ImproveOptions::rounds`]; the
    /// last swap pass after them is not counted).
    pub swaps: usize,
    /// The area of the surface the face's triangles cover, free of the chordal deficit of
    /// their flat area ([`covered`]): against the face's trimmed area, a check of its trim that
    /// does not depend on the spacing.
    pub covered_area: f64,
    /// How far the covered area's extrapolation may be off ([`covered::Covered::uncertainty`]).
    pub covered_uncertainty: f64,
}

/// How the surface stage works: its limit and every threshold of its edges, fronts and
/// improvement, with their defaults in one place ([`Default`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceOptions {
    /// The stage stops with [`SurfaceError::TooLarge`] once the faces together would make more
    /// triangles (memory stays bounded whatever the field asks); an edge that would take more
    /// nodes is refused too. Default: no limit.
    pub max_triangles: usize,
    /// A field whose edges' spacing predicts ([`edges::predicted_triangles`]) more than this
    /// many times `max_triangles` is refused before any face is meshed; below it the budget
    /// itself stops the faces while they are meshed. The prediction is exact for a uniform
    /// spacing only: a field finer inside a face than on its boundary makes more. Default 10.
    pub prediction_margin: f64,
    /// Chords per model edge for its metric length ∫ √(tᵀMt) ds (the field at each chord's
    /// middle), at least 1. Default 256.
    pub edge_samples: usize,
    /// The advancing front's thresholds.
    pub front: front::FrontOptions,
    /// The improvement's thresholds (swaps and smoothing).
    pub improve: improve::ImproveOptions,
}

impl Default for SurfaceOptions {
    fn default() -> SurfaceOptions {
        SurfaceOptions {
            max_triangles: usize::MAX,
            prediction_margin: 10.0,
            edge_samples: 256,
            front: front::FrontOptions::default(),
            improve: improve::ImproveOptions::default(),
        }
    }
}

/// Mesh every face of `model` with the spacing of `field`: the surface stage.
///
/// Every model edge is discretised once ([`edges::discretise`]), then every face is
/// triangulated by its advancing front ([`front::mesh_face`]), faces in parallel; the grid is
/// the same for any thread count. The field is given to the fronts with its stretching held to
/// [`sizing::FRONT_RATIO`]. `progress(faces done, faces)` is called as faces finish (from any
/// thread). Returns the grid and the counts of each face.
pub fn mesh(
    model: &Model,
    field: &SizingField,
    options: &SurfaceOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(SurfaceMesh, Vec<FaceReport>), SurfaceError> {
    let max_triangles = options.max_triangles;
    let capped = field.with_ratio_at_most(sizing::FRONT_RATIO); // the fronts' ratio
    let field = capped.as_ref().unwrap_or(field);
    let budget = front::Budget::new(max_triangles);
    let mut nodes = edges::discretise(model, field, options)?;
    // Refuse at once a field that asks for far more than the budget (the budget itself stops
    // the others while they are meshed).
    let predicted = edges::predicted_triangles(model, &nodes);
    if predicted > options.prediction_margin * max_triangles as f64 {
        return Err(SurfaceError::TooLarge {
            place: format!("the edges' spacing implies about {predicted:.3e} triangles"),
        });
    }
    let done = std::sync::atomic::AtomicUsize::new(0);
    let n = model.faces.len();
    let results: Vec<Result<front::FaceGrid, SurfaceError>> = (0..n)
        .into_par_iter()
        .map(|f| {
            let r = front::mesh_face(model, f, &nodes, field, &budget, options);
            if r.is_err() {
                // The stage has failed: the other faces stop soon after.
                budget.fail();
            }
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, n);
            r
        })
        .collect();
    // The failure to report: the first face's in order that failed on its own, not one stopped
    // because another had failed (reported as a budget run out). Which faces got to fail before
    // the others stopped can depend on the threads; every one reported is a real failure.
    if let Some(e) =
        results.iter().find_map(|r| r.as_ref().err().filter(|e| !matches!(e, SurfaceError::TooLarge { .. })))
    {
        return Err(e.clone());
    }
    let mut mesh = SurfaceMesh {
        tags: model.tags.iter().map(|t| Tag { name: t.name.clone(), bc: t.bc }).collect(),
        ..SurfaceMesh::default()
    };
    let mut reports = Vec::new();
    for (f, r) in results.into_iter().enumerate() {
        let g = r?;
        // Local nodes: boundary ones are global already; new ones are appended in order.
        let mut global = Vec::with_capacity(g.points.len());
        for (k, p) in g.points.iter().enumerate() {
            match g.global[k] {
                Some(id) => global.push(id),
                None => {
                    global.push(nodes.points.len() as u32);
                    nodes.points.push(*p);
                }
            }
        }
        let sense = model.faces[f].sense;
        for t in &g.triangles {
            let [a, b, c] = t.map(|i| global[i as usize]);
            mesh.triangles.push(if sense { [a, b, c] } else { [a, c, b] });
            mesh.faces.push(f as u32);
            mesh.tag_of.push(model.faces[f].tag as u32);
        }
        reports.push(FaceReport {
            triangles: g.triangles.len(),
            interior_nodes: g.global.iter().filter(|x| x.is_none()).count(),
            swaps: g.swaps,
            covered_area: g.covered.area,
            covered_uncertainty: g.covered.uncertainty,
        });
    }
    mesh.points = nodes.points;
    mesh.compact();
    Ok((mesh, reports))
}

/// Triangulate face `f` again after some of its boundary nodes moved (viscous layers sliding
/// along a symmetry plane push the plane's loop out to the layers' top).
///
/// `points` are the grid's nodes so far — the surface grid's nodes first, as [`mesh()`]
/// numbered them with the same `options` — and `moved` pairs a surface node with the node that
/// replaces it on the face's loops. The loops are the face's edge nodes (found again by their
/// exact positions), with the moved ones replaced; the face is then meshed as [`mesh()`] meshes
/// it, its triangles drawn from a budget of [`SurfaceOptions::max_triangles`] of its own.
/// Returns the new interior nodes (numbered from `points.len()`) and the triangles.
pub fn remesh_face(
    model: &Model,
    f: usize,
    field: &SizingField,
    points: &[mesh::Point3],
    moved: &[(u32, u32)],
    options: &SurfaceOptions,
) -> Result<(Vec<mesh::Point3>, Vec<[u32; 3]>), SurfaceError> {
    use std::collections::HashMap;
    let capped = field.with_ratio_at_most(sizing::FRONT_RATIO); // the fronts' ratio
    let field = capped.as_ref().unwrap_or(field);
    let nodes = edges::discretise(model, field, options)?;
    let key = |p: &mesh::Point3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
    let by_place: HashMap<[u64; 3], u32> = points.iter().enumerate().map(|(i, p)| (key(p), i as u32)).collect();
    let moved: HashMap<u32, u32> = moved.iter().copied().collect();
    let face =
        model.faces.get(f).ok_or_else(|| SurfaceError::Geometry { face: f + 1, message: "no such face".into() })?;
    // The face's loop nodes, renumbered: local node → grid node.
    let mut alt = edges::EdgeNodes { points: Vec::new(), edges: vec![Vec::new(); nodes.edges.len()] };
    let mut grid_of: Vec<u32> = Vec::new();
    let mut local: HashMap<u32, u32> = HashMap::new();
    for l in &face.loops {
        for c in &l.coedges {
            let e = c.edge.index();
            if !alt.edges[e].is_empty() {
                continue;
            }
            for &(id, s) in &nodes.edges[e] {
                let p = nodes.points[id as usize];
                let g = *by_place.get(&key(&p)).ok_or_else(|| SurfaceError::Geometry {
                    face: f + 1,
                    message: format!(
                        "edge node ({:.6e}, {:.6e}, {:.6e}) is not a node of the surface grid",
                        p.x, p.y, p.z
                    ),
                })?;
                let g = moved.get(&g).copied().unwrap_or(g);
                let k = *local.entry(g).or_insert_with(|| {
                    alt.points.push(points[g as usize]);
                    grid_of.push(g);
                    (grid_of.len() - 1) as u32
                });
                alt.edges[e].push((k, s));
            }
        }
    }
    let budget = front::Budget::new(options.max_triangles);
    let g = front::mesh_face(model, f, &alt, field, &budget, options)?;
    let mut new_points = Vec::new();
    let mut id = Vec::with_capacity(g.points.len());
    for (k, p) in g.points.iter().enumerate() {
        match g.global[k] {
            Some(a) => id.push(grid_of[a as usize]),
            None => {
                id.push((points.len() + new_points.len()) as u32);
                new_points.push(*p);
            }
        }
    }
    let sense = face.sense;
    let triangles = g
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| id[i as usize]);
            if sense {
                [a, b, c]
            } else {
                [a, c, b]
            }
        })
        .collect();
    Ok((new_points, triangles))
}
