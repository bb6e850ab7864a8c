//! A surface triangulation: points, triangles (counter-clockwise seen from outside the domain,
//! i.e. normals pointing out of the fluid region's boundary as the model orients its shells), and
//! for each triangle the model face it lies on and the face's boundary tag.

use crate::{Point3, Vector3};

/// A named boundary tag with its boundary-condition number.
#[derive(Clone, Debug, PartialEq)]
pub struct Tag {
    /// Name (e.g. `wing`).
    pub name: String,
    /// Boundary-condition number (e.g. 4000).
    pub bc: i32,
}

/// A surface grid.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceMesh {
    /// Node coordinates.
    pub points: Vec<Point3>,
    /// Triangles as node indices.
    pub triangles: Vec<[u32; 3]>,
    /// The model face (0-based) of each triangle.
    pub faces: Vec<u32>,
    /// The tag (index into `tags`) of each triangle.
    pub tag_of: Vec<u32>,
    /// The boundary tags.
    pub tags: Vec<Tag>,
}

impl SurfaceMesh {
    /// The (non-unit) normal (b − a) × (c − a) of triangle t: twice its area along its normal.
    pub fn normal(&self, t: usize) -> Vector3 {
        let [a, b, c] = self.triangles[t].map(|i| self.points[i as usize]);
        (b - a).cross(&(c - a))
    }

    /// Drop points no triangle uses, renumbering the rest in order of first use.
    pub fn compact(&mut self) {
        let mut map = vec![u32::MAX; self.points.len()];
        let mut points = Vec::new();
        for t in &mut self.triangles {
            for v in t.iter_mut() {
                if map[*v as usize] == u32::MAX {
                    map[*v as usize] = points.len() as u32;
                    points.push(self.points[*v as usize]);
                }
                *v = map[*v as usize];
            }
        }
        self.points = points;
    }

    /// The undirected edges, each once, as (smaller, larger) node pairs, sorted.
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let mut e: Vec<(u32, u32)> = self
            .triangles
            .iter()
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .map(|(a, b)| (a.min(b), a.max(b)))
            .collect();
        e.sort_unstable();
        e.dedup();
        e
    }
}
