//! Volume grids: advancing layers (viscous prisms or tetrahedra) on the wall faces, then the 3D
//! advancing front (inviscid tetrahedra) from the layers' top and the other faces, with front
//! closure and quality improvement.
//!
//! * [`layers`] — advancing layers: directions, stops, cells.
//! * [`predicates`] — exact orientation and segment/triangle/tetrahedron tests.
//! * [`vector`] — point arithmetic on `[f64; 3]`.
//! * [`metric`] — the local map T of the sizing metric (M = TᵀT).
//! * [`tetmesh`] — the mesh every operator edits: slots, balls, face neighbours, validation.
//! * [`cavity`] — the one edit of the mesh: a cavity collected, checked, then committed.
//! * [`boundary`] — the boundary's triangles while the adaptation merges boundary nodes.
//! * [`boxtree`] — an octree of boxes changed one at a time: the front's index by place.
//! * [`delaunay`] — the incremental Delaunay tetrahedralisation (Bowyer–Watson, exact).
//! * [`bulk`] — the Delaunay bulk away from the boundary, refined to the field.
//! * [`front`] — the front: oriented faces by node set, by place and by turn.
//! * [`generate`] — the advancing front, its decomposition into halves and its closure ladder.
//! * [`recovery`] — a closed part of the front filled by the Delaunay kernel with its faces recovered.
//! * [`improve`] — face swaps, edge removal and smoothing of the poor tetrahedra.
//! * [`estimate`] — predicted tetrahedron and node counts from the field alone.
//!
//! [`mesh()`] is the whole stage for tetrahedra: surface grid + sizing field →
//! [`mesh::VolumeMesh`]; [`mesh_layered`] grows the layers first and fills the rest with
//! [`fill`] (the faces the layers slide along triangulated again by the caller's [`Remesh`]).
#![warn(missing_docs)]

pub mod boundary;
pub mod boxtree;
pub mod bulk;
pub mod cavity;
pub mod delaunay;
pub mod estimate;
pub mod front;
pub mod generate;
pub mod improve;
pub mod layers;
pub mod metric;
pub mod predicates;
pub mod recovery;
pub mod tetmesh;
pub mod vector;

use mesh::{SurfaceMesh, VolumeMesh};
use sizing::SizingField;

pub use generate::{FrontError, FrontStats};

/// Why a volume grid could not be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum VolumeError {
    /// The surface grid encloses no volume (no far field, or a shell turned inside out).
    #[error("the surface grid encloses no volume (signed volume {0:.6e}): a volume grid needs a far field around the bodies")]
    NoVolume(f64),
    /// The front could not be closed.
    #[error(transparent)]
    Front(#[from] FrontError),
    /// The layers could not be grown.
    #[error(transparent)]
    Layers(#[from] layers::LayerError),
    /// A face the layers slide along could not be triangulated again.
    #[error("face {face} (which the layers slide along) could not be triangulated again: {message}")]
    Remesh {
        /// The face (1-based).
        face: usize,
        /// Why.
        message: String,
    },
}

/// What the volume stage did, for the report.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VolumeReport {
    /// The front's counters.
    pub front: FrontStats,
    /// The improvement's counters.
    pub improve: improve::ImproveStats,
    /// Seconds of the front and of the improvement.
    pub seconds: (f64, f64),
    /// The Delaunay bulk, when the field is isotropic and the region large ([`bulk`]).
    pub bulk: Option<BulkReport>,
    /// The model face of each boundary node the adaptation merged away from inside a face, in
    /// order (on a field stretched past [`sizing::FRONT_RATIO`]: [`improve::adapt_boundary`]).
    pub merged: Vec<u32>,
    /// Boundary nodes the adaptation merged away along model edges.
    pub merged_on_edges: usize,
}

/// What the Delaunay bulk did, for the report.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BulkReport {
    /// Its tetrahedra.
    pub tetrahedra: usize,
    /// Nodes the refinement inserted.
    pub inserted: usize,
    /// Tetrahedra dropped so that its boundary is a manifold.
    pub peeled: usize,
    /// Faces of its boundary (the front's second start, beside the region's boundary).
    pub faces: usize,
    /// Seconds.
    pub seconds: f64,
    /// Times the front was run again with the bulk's tetrahedra round a place it could not
    /// close dropped ([`VolumeOptions::bulk_retries`] at most).
    pub retries: usize,
    /// Why the front could not close the gap between the region's boundary and the bulk's, when
    /// it could not: the region was then filled by the front alone (the bulk's tetrahedra
    /// dropped).
    pub abandoned: Option<String>,
}

/// How the volume stage works: its limits, how it is decomposed, when it makes the Delaunay
/// bulk — every threshold of the stage with its default in one place ([`Default`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeOptions {
    /// The stage stops with [`FrontError::TooLarge`] once the grid would hold more tetrahedra
    /// (memory stays bounded whatever the field asks). Default: no limit.
    pub max_tetrahedra: usize,
    /// The front's thresholds, and from how many faces it is advanced in halves.
    pub front: generate::FrontOptions,
    /// The improvement's thresholds, and from how many tetrahedra it works in halves.
    pub improve: improve::ImproveOptions,
    /// The viscous layers' thresholds ([`mesh_layered`]).
    pub layers: layers::LayerOptions,
    /// The Delaunay bulk ([`bulk`]) is made for regions bounded by at least this many faces, on
    /// an isotropic field (`usize::MAX`: never). Default 2048: smaller regions' bulk would be
    /// thin.
    pub bulk_faces: usize,
    /// Where the front cannot close the gap to the bulk, the bulk's tetrahedra within this many
    /// spacings of the place are dropped and the front run again, the ball doubling each time.
    /// Default 10.
    pub bulk_retry_radius: f64,
    /// At most this many such retries; then the region is filled by the front alone. Default 3.
    pub bulk_retries: usize,
}

impl Default for VolumeOptions {
    fn default() -> VolumeOptions {
        VolumeOptions {
            max_tetrahedra: usize::MAX,
            front: generate::FrontOptions::default(),
            improve: improve::ImproveOptions::default(),
            layers: layers::LayerOptions::default(),
            bulk_faces: 2048,
            bulk_retry_radius: 10.0,
            bulk_retries: 3,
        }
    }
}

/// Fill the domain the surface grid bounds with tetrahedra sized by the field: the volume
/// stage for inviscid grids.
///
/// The domain is what the outer shell encloses minus what the other shells enclose; the grid's
/// boundary triangles are the surface grid's, turned to face out of the domain
/// ([`SurfaceMesh::orient_as_domain`]); its nodes are the surface nodes (same numbers) followed
/// by the interior ones. `progress(tetrahedra, open faces)` is called now and then.
///
/// On a field stretched past [`sizing::FRONT_RATIO`] the surface grid was made at that ratio
/// (`surface::mesh`), and the boundary is adapted with the tetrahedra
/// ([`improve::adapt_boundary`]): nodes inside model faces may be merged along them. The
/// boundary's nodes are then the surface nodes that are left, first and in their order, and
/// [`VolumeReport::merged`] counts the others by face.
pub fn mesh(
    surface: &SurfaceMesh,
    field: &SizingField,
    options: &VolumeOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(VolumeMesh, VolumeReport), VolumeError> {
    let boundary = oriented(surface)?;
    let Filled { interior, tetrahedra: tets, mut report } =
        fill(&boundary.points, &boundary.triangles, field, options, progress)?;
    let mut grid = VolumeMesh::tetrahedral(boundary, tets);
    let nodes = grid.surface.points.len();
    grid.surface.points.extend(interior);
    if field.with_ratio_at_most(sizing::FRONT_RATIO).is_some() {
        // The boundary was made at the front's ratio: adapt it to the field's with the
        // tetrahedra (boundary nodes inside faces merged along them).
        let t = std::time::Instant::now();
        let mut points: Vec<predicates::P> = grid.surface.points.iter().map(|p| [p.x, p.y, p.z]).collect();
        let s = &grid.surface;
        let (stats, adapted) = improve::adapt_boundary(
            &mut points,
            &mut grid.tets,
            nodes,
            &s.triangles,
            &s.faces,
            field,
            &options.improve,
        );
        let pick = |of: &[u32]| adapted.origin.iter().map(|&t| of[t as usize]).collect::<Vec<u32>>();
        let (faces, tag_of) = (pick(&s.faces), pick(&s.tag_of));
        grid.surface.points = points.iter().map(|p| mesh::Point3::new(p[0], p[1], p[2])).collect();
        grid.surface.triangles = adapted.triangles;
        grid.surface.faces = faces;
        grid.surface.tag_of = tag_of;
        report.improve += stats;
        report.seconds.1 += t.elapsed().as_secs_f64();
        report.merged = adapted.merged;
        report.merged_on_edges = adapted.merged_on_edges;
    }
    Ok((grid, report))
}

/// The surface grid turned to face out of the domain, refused when it encloses no volume.
fn oriented(surface: &SurfaceMesh) -> Result<SurfaceMesh, VolumeError> {
    let mut boundary = surface.clone();
    let enclosed = boundary.orient_as_domain();
    let scale = geometry::Aabb::from_points(&surface.points).diagonal();
    if !(enclosed > 1e-12 * scale.powi(3)) {
        return Err(VolumeError::NoVolume(enclosed));
    }
    Ok(boundary)
}

/// Fill the region that `faces` (on `points`, turned out of the region) bound with tetrahedra
/// sized by the field. Returns the new interior nodes (numbered after `points`), the
/// tetrahedra and the report; the faces' nodes do not move.
pub fn fill(
    points: &[mesh::Point3],
    faces: &[[u32; 3]],
    field: &SizingField,
    options: &VolumeOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Filled, VolumeError> {
    let max_tetrahedra = options.max_tetrahedra;
    // The region's boundary nodes, in their order: numbered first, and fixed.
    let mut ids: Vec<u32> = faces.iter().flatten().copied().collect();
    ids.sort_unstable();
    ids.dedup();
    let mut local = vec![u32::MAX; points.len()];
    for (k, &g) in ids.iter().enumerate() {
        local[g as usize] = k as u32;
    }
    let front_points: Vec<predicates::P> = ids.iter().map(|&g| points[g as usize]).map(|p| [p.x, p.y, p.z]).collect();
    let outward: Vec<[u32; 3]> = faces.iter().map(|f| f.map(|v| local[v as usize])).collect();
    let nb = ids.len();
    // The front is given the field with its stretching held to `sizing::FRONT_RATIO` (the
    // paper's sonic-boom sources reach 20–80; the front closes at 8); the improvement adapts
    // the grid to the whole field.
    let capped = field.with_ratio_at_most(sizing::FRONT_RATIO);
    let front_field = capped.as_ref().unwrap_or(field);
    let t0 = std::time::Instant::now();
    // The Delaunay bulk away from the boundary; the front then fills the gap between the
    // region's boundary and the bulk's (its nodes numbered after the boundary's).
    let bulk = if faces.len() >= options.bulk_faces && !field.is_anisotropic() {
        let b = bulk::build(&front_points, &outward, field, max_tetrahedra, &|made| progress(made, 0))
            .map_err(|limit| FrontError::TooLarge { limit })?;
        Some(b)
    } else {
        None
    };
    let bulk_seconds = t0.elapsed().as_secs_f64();
    // The front from the region's boundary, and the bulk's when there is one.
    let run_front = |bulk: Option<&bulk::Bulk>| {
        let mut front_points = front_points.clone();
        let mut front_faces = outward.clone();
        if let Some(b) = bulk {
            front_points.extend_from_slice(&b.points[..b.interface]);
            front_faces.extend(b.faces.iter().map(|f| f.map(|v| nb as u32 + v)));
        }
        // The front faces the unmeshed side: the faces turned into the region.
        let inward: Vec<[u32; 3]> = front_faces.iter().map(|f| [f[0], f[2], f[1]]).collect();
        let on_front = front_points.len();
        // The budget and the progress count the bulk's tetrahedra too.
        let made_before = bulk.map_or(0, |b| b.tets.len());
        let progress_on = |made: usize, open: usize| progress(made_before + made, open);
        let budget = max_tetrahedra.saturating_sub(made_before);
        let g = generate::decomposed(front_points, &inward, front_field, &progress_on, budget, &options.front)?;
        Ok::<_, FrontError>(g.finish(on_front))
    };
    let t1 = std::time::Instant::now();
    // A gap the front cannot close: the bulk less its tetrahedra round the place, again, in
    // wider balls; in the end the region by the front alone, as before the bulk.
    let (mut bulk, mut retries, mut abandoned) = (bulk, 0, None);
    let (mut pts, mut tets, stats) = loop {
        match run_front(bulk.as_ref()) {
            Ok(grid) => break grid,
            Err(e) if e.place().is_some() && bulk.is_some() && retries < options.bulk_retries => {
                let [x, y, z] = e.place().unwrap_or_default();
                let h = field.spacing(&mesh::Point3::new(x, y, z));
                let radius = options.bulk_retry_radius * (1u64 << retries.min(60)) as f64 * h;
                bulk = bulk.map(|b| b.without_near(&[x, y, z], radius));
                retries += 1;
            }
            Err(e) if e.place().is_some() && bulk.is_some() => {
                abandoned = Some(e.to_string());
                break run_front(None)?;
            }
            Err(e) => return Err(e.into()),
        }
    };
    let bulk_report = bulk.map(|b| {
        if abandoned.is_none() {
            // The bulk's own nodes after the front's.
            let (interface, rest) = (b.interface as u32, pts.len() as u32);
            pts.extend_from_slice(&b.points[b.interface..]);
            let map = |v: u32| if v < interface { nb as u32 + v } else { rest + v - interface };
            tets.extend(b.tets.iter().map(|t| t.map(map)));
        }
        BulkReport {
            tetrahedra: if abandoned.is_some() { 0 } else { b.tets.len() },
            inserted: b.inserted,
            peeled: b.peeled,
            faces: b.faces.len(),
            seconds: bulk_seconds,
            retries,
            abandoned,
        }
    });
    let t2 = std::time::Instant::now();
    let improved = improve::improve_decomposed(&mut pts, &mut tets, nb, field, &options.improve);
    let seconds = (t2.duration_since(t1).as_secs_f64(), t2.elapsed().as_secs_f64());
    let base = points.len() as u32;
    let tets = tets
        .iter()
        .map(|t| t.map(|v| if (v as usize) < nb { ids[v as usize] } else { base + v - nb as u32 }))
        .collect();
    let interior = pts[nb..].iter().map(|p| mesh::Point3::new(p[0], p[1], p[2])).collect();
    let report = VolumeReport {
        front: stats,
        improve: improved,
        seconds,
        bulk: bulk_report,
        merged: Vec::new(),
        merged_on_edges: 0,
    };
    Ok(Filled { interior, tetrahedra: tets, report })
}

/// What [`raise_to_bound`] did, for the report.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BoundReport {
    /// The bound on the least dihedral angle, degrees.
    pub bound_deg: f64,
    /// Tetrahedra below it before and after.
    pub below_before: usize,
    /// See `below_before`.
    pub below_after: usize,
    /// The changes made.
    pub stats: improve::ImproveStats,
    /// Seconds.
    pub seconds: f64,
}

/// The user's bound on the least dihedral angle (the case's `[volume] min_dihedral`): every
/// tetrahedron of `grid.tets[from..]` (the inviscid ones) whose least dihedral sine — in the
/// field's metric when it stretches — is below sin `bound_deg` is worked on by
/// [`improve::raise_to`] (a dihedral angle above 180° − bound counts as below too: the sine
/// sees both). The boundary's nodes, and the nodes of the layers' cells and of the tetrahedra
/// before `from`, do not move; nodes of edge splits are appended to the grid's points.
pub fn raise_to_bound(
    grid: &mut VolumeMesh,
    from: usize,
    field: &SizingField,
    bound_deg: f64,
    options: &improve::ImproveOptions,
) -> BoundReport {
    let t0 = std::time::Instant::now();
    let n = grid.surface.points.len();
    let from = from.min(grid.tets.len());
    let mut held = vec![false; n];
    let mut hold = |vs: &[u32]| vs.iter().for_each(|&v| held[v as usize] = true);
    grid.surface.triangles.iter().for_each(|t| hold(t));
    grid.quads.iter().for_each(|q| hold(q));
    grid.prisms.iter().for_each(|c| hold(c));
    grid.pyramids.iter().for_each(|c| hold(c));
    grid.tets[..from].iter().for_each(|t| hold(t));
    // The inviscid tetrahedra's nodes, the held ones first (in order), then the free ones.
    let mut used = vec![false; n];
    grid.tets[from..].iter().flatten().for_each(|&v| used[v as usize] = true);
    let mut global: Vec<u32> = (0..n as u32).filter(|&v| used[v as usize] && held[v as usize]).collect();
    let fixed = global.len();
    global.extend((0..n as u32).filter(|&v| used[v as usize] && !held[v as usize]));
    let mut local = vec![u32::MAX; n];
    for (l, &g) in global.iter().enumerate() {
        local[g as usize] = l as u32;
    }
    let mut pts: Vec<predicates::P> =
        global.iter().map(|&g| grid.surface.points[g as usize]).map(|p| [p.x, p.y, p.z]).collect();
    let mut tets: Vec<[u32; 4]> = grid.tets[from..].iter().map(|t| t.map(|v| local[v as usize])).collect();
    let count = global.len();
    let r = improve::raise_to(&mut pts, &mut tets, fixed, field, bound_deg.to_radians().sin(), options);
    // Back: the free nodes where they moved to, the new nodes after the grid's.
    for (l, &g) in global.iter().enumerate().skip(fixed) {
        let p = pts[l];
        grid.surface.points[g as usize] = mesh::Point3::new(p[0], p[1], p[2]);
    }
    grid.surface.points.extend(pts[count..].iter().map(|p| mesh::Point3::new(p[0], p[1], p[2])));
    let to_global = |l: u32| if (l as usize) < count { global[l as usize] } else { (n + l as usize - count) as u32 };
    grid.tets.truncate(from);
    grid.tets.extend(tets.iter().map(|t| t.map(to_global)));
    BoundReport {
        bound_deg,
        below_before: r.below_before,
        below_after: r.below_after,
        stats: r.stats,
        seconds: t0.elapsed().as_secs_f64(),
    }
}

/// What [`fill`] makes: the new interior nodes (numbered after the given points), the
/// tetrahedra, and the report.
#[derive(Clone, Debug)]
pub struct Filled {
    /// New nodes inside the region, numbered after the given points.
    pub interior: Vec<mesh::Point3>,
    /// Tetrahedra on the given points and the new ones.
    pub tetrahedra: Vec<[u32; 4]>,
    /// The front's and the improvement's counters and seconds.
    pub report: VolumeReport,
}

/// What the layered volume stage did, for the report (the paper's Tables 2–3 split).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LayeredReport {
    /// The layers' counters.
    pub layers: layers::LayerStats,
    /// Viscous cells: prisms, pyramids, tetrahedra.
    pub viscous: (usize, usize, usize),
    /// Seconds of the layers (with the faces triangulated again).
    pub layer_seconds: f64,
    /// Faces triangulated again because the layers slide along them.
    pub remeshed_faces: usize,
    /// The inviscid front's report.
    pub inviscid: VolumeReport,
    /// Tetrahedra of the inviscid part.
    pub inviscid_tetrahedra: usize,
}

/// Triangulate face `face` again with its wall nodes moved: given the nodes so far and the
/// moved ones as (old node, new node), return the new interior nodes (numbered after the nodes
/// given) and the face's triangles (either turn). Supplied by the caller, which owns the model
/// and the surface mesher.
pub type Remesh<'a> =
    dyn Fn(u32, &[mesh::Point3], &[(u32, u32)]) -> Result<(Vec<mesh::Point3>, Vec<[u32; 3]>), String> + 'a;

/// Viscous layers on the wall faces, then the inviscid front from their top: the whole volume
/// stage of a RANS grid. The faces the layers slide along are triangulated again by `remesh`.
/// Layer cells come first in the grid's tetrahedra; the grid's nodes are renumbered so that
/// every node is used.
pub fn mesh_layered(
    surface: &SurfaceMesh,
    field: &SizingField,
    spec: &layers::LayerSpec,
    remesh: &Remesh,
    options: &VolumeOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(VolumeMesh, LayeredReport), VolumeError> {
    let max_tetrahedra = options.max_tetrahedra;
    let t0 = std::time::Instant::now();
    let boundary = oriented(surface)?;
    let grown = layers::grow(&boundary, field, spec, &options.layers)?;
    let mut points = grown.points.clone();
    let slid: std::collections::BTreeSet<u32> = grown.slides.iter().map(|s| s.0).collect();
    let is_wall = |t: usize| spec.walls.get(boundary.faces[t] as usize).copied().unwrap_or(false);
    let mut out = SurfaceMesh { tags: boundary.tags.clone(), ..SurfaceMesh::default() };
    let mut front: Vec<[u32; 3]> = Vec::new();
    for (t, &tri) in boundary.triangles.iter().enumerate() {
        if slid.contains(&boundary.faces[t]) {
            continue;
        }
        out.triangles.push(tri);
        out.faces.push(boundary.faces[t]);
        out.tag_of.push(boundary.tag_of[t]);
        front.push(if is_wall(t) { grown.top[t] } else { tri });
    }
    for (f, moved) in &grown.slides {
        let old: Vec<usize> = (0..boundary.triangles.len()).filter(|&t| boundary.faces[t] == *f).collect();
        let normal: mesh::Vector3 = old.iter().map(|&t| boundary.normal(t)).sum();
        let tag = boundary.tag_of[old[0]];
        let (new_points, tris) =
            remesh(*f, &points, moved).map_err(|message| VolumeError::Remesh { face: *f as usize + 1, message })?;
        points.extend(new_points);
        for mut tri in tris {
            let [a, b, c] = tri.map(|v| points[v as usize]);
            if (b - a).cross(&(c - a)).dot(&normal) < 0.0 {
                tri.swap(1, 2);
            }
            out.triangles.push(tri);
            out.faces.push(*f);
            out.tag_of.push(tag);
            front.push(tri);
        }
    }
    let mut grid = VolumeMesh::default();
    for side in &grown.sides {
        match side.nodes {
            layers::SideNodes::Triangle(tri) => {
                out.triangles.push(tri);
                out.faces.push(side.face);
                out.tag_of.push(side.tag);
            }
            layers::SideNodes::Quad(quad) if spec.elements == layers::Elements::Tet => {
                for tri in mesh::volume::split_quad(quad) {
                    out.triangles.push(tri);
                    out.faces.push(side.face);
                    out.tag_of.push(side.tag);
                }
            }
            layers::SideNodes::Quad(quad) => {
                grid.quads.push(quad);
                grid.quad_faces.push(side.face);
                grid.quad_tag_of.push(side.tag);
            }
        }
    }
    let layer_seconds = t0.elapsed().as_secs_f64();
    let viscous = (grown.prisms.len(), grown.pyramids.len(), grown.tets.len());
    let budget = max_tetrahedra.saturating_sub(grown.tets.len() + 3 * grown.prisms.len());
    let Filled { interior, tetrahedra: tets, report: inviscid } =
        fill(&points, &front, field, &VolumeOptions { max_tetrahedra: budget, ..*options }, progress)?;
    points.extend(interior);
    let inviscid_tetrahedra = tets.len();
    grid.tets = grown.tets;
    grid.tets.extend(tets);
    grid.prisms = grown.prisms;
    grid.pyramids = grown.pyramids;
    out.points = points;
    grid.surface = out;
    compact(&mut grid);
    let report = LayeredReport {
        layers: grown.stats,
        viscous,
        layer_seconds,
        remeshed_faces: grown.slides.len(),
        inviscid,
        inviscid_tetrahedra,
    };
    Ok((grid, report))
}

/// Drop the nodes nothing uses (the old interior nodes of faces triangulated again), keeping
/// the others' order.
fn compact(grid: &mut VolumeMesh) {
    let n = grid.surface.points.len();
    let mut used = vec![false; n];
    let s = &grid.surface;
    for v in s.triangles.iter().flatten().chain(grid.quads.iter().flatten()) {
        used[*v as usize] = true;
    }
    for v in grid.tets.iter().flatten().chain(grid.prisms.iter().flatten()).chain(grid.pyramids.iter().flatten()) {
        used[*v as usize] = true;
    }
    if used.iter().all(|&u| u) {
        return;
    }
    let mut map = vec![u32::MAX; n];
    let mut points = Vec::with_capacity(n);
    for i in 0..n {
        if used[i] {
            map[i] = points.len() as u32;
            points.push(grid.surface.points[i]);
        }
    }
    let m = |v: &mut u32| *v = map[*v as usize];
    grid.surface.points = points;
    grid.surface.triangles.iter_mut().flatten().for_each(m);
    grid.quads.iter_mut().flatten().for_each(m);
    grid.tets.iter_mut().flatten().for_each(m);
    grid.prisms.iter_mut().flatten().for_each(m);
    grid.pyramids.iter_mut().flatten().for_each(m);
}
