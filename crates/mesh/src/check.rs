//! Validity of a surface grid (SPEC §6): every shell closed, manifold and consistently oriented
//! — each edge of a closed shell used by exactly two triangles, once in each direction — and no
//! degenerate triangle.

use std::collections::HashMap;

use crate::SurfaceMesh;

/// A defect of a surface grid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Defect {
    /// An edge of a closed shell used by one triangle only (a hole).
    #[error("hole: edge {0}–{1} has a triangle on one side only (model face {2})")]
    Open(u32, u32, u32),
    /// An edge used by more than two triangles.
    #[error("non-manifold edge {0}–{1}: {2} triangles")]
    NonManifold(u32, u32, usize),
    /// Two triangles run along an edge in the same direction.
    #[error("inconsistent orientation across edge {0}–{1} (model faces {2} and {3})")]
    Orientation(u32, u32, u32, u32),
    /// A triangle with a repeated node or zero area.
    #[error("degenerate triangle {0} (model face {1})")]
    Degenerate(usize, u32),
}

/// Check the triangles on the model faces of each closed shell (`shells`: lists of 0-based model
/// faces). Returns every defect found (empty: valid).
pub fn closed_shells(mesh: &SurfaceMesh, shells: &[Vec<u32>]) -> Vec<Defect> {
    let mut defects = Vec::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] || mesh.normal(t).norm() == 0.0 {
            defects.push(Defect::Degenerate(t, mesh.faces[t]));
        }
    }
    for shell in shells {
        let mut uses: HashMap<(u32, u32), Vec<(bool, u32)>> = HashMap::new();
        for (t, tri) in mesh.triangles.iter().enumerate() {
            if !shell.contains(&mesh.faces[t]) {
                continue;
            }
            for (a, b) in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])] {
                uses.entry((a.min(b), a.max(b))).or_default().push((a < b, mesh.faces[t]));
            }
        }
        let mut keys: Vec<_> = uses.keys().copied().collect();
        keys.sort_unstable();
        for k in keys {
            let u = &uses[&k];
            match u.len() {
                1 => defects.push(Defect::Open(k.0, k.1, u[0].1)),
                2 if u[0].0 == u[1].0 => defects.push(Defect::Orientation(k.0, k.1, u[0].1, u[1].1)),
                2 => {}
                n => defects.push(Defect::NonManifold(k.0, k.1, n)),
            }
        }
    }
    defects
}
