//! Gmsh `.msh`, ASCII: format 4.1 (entities: one surface per tag, one volume; physical groups
//! named after the tags, and `fluid` for the cells) and format 2.2 (for older readers such as
//! OpenFOAM's `gmshToFoam`). Cells are tetrahedra (type 4), pyramids (7) and prisms (6), faces
//! triangles (2) and quadrilaterals (3), in Gmsh's node orders, which are ours (a prism's
//! bottom turned towards its top, a pyramid's base towards its apex). The reader takes both
//! versions' faces and cells (points and lines are skipped), tagging each face by its physical
//! group (4.1: its surface entity's first physical group, else the entity) with the group's
//! name. The reader also takes binary 4.1 (`gmsh -bin`: headers and names in ASCII, section
//! bodies in binary with 4-byte `int`, 8-byte `size_t` and `double`, either byte order, told by
//! the `1` after the format line); the same parsing reads both, through [`Msh`].

use std::collections::HashMap;
use std::io::{self, Write};

use super::values::{clip, count, Bad, Binary, Tokens, Values};
use crate::{Point3, VolumeMesh};

/// The entity (dim, tag) each node is written on: the surface of its first triangle, else
/// the volume.
fn node_entities(grid: &VolumeMesh) -> Vec<(u8, u32)> {
    let s = &grid.surface;
    let mut e = vec![(3u8, 1u32); s.points.len()];
    for (t, tri) in s.triangles.iter().enumerate().rev() {
        for &v in tri {
            e[v as usize] = (2, s.tag_of[t] + 1);
        }
    }
    e
}

fn bbox(points: impl Iterator<Item = Point3>) -> [f64; 6] {
    let mut b = [f64::INFINITY, f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
    for p in points {
        for k in 0..3 {
            b[k] = b[k].min(p[k]);
            b[k + 3] = b[k + 3].max(p[k]);
        }
    }
    if b[0] > b[3] {
        b = [0.0; 6];
    }
    b
}

fn quoted(name: &str) -> String {
    name.replace('"', "'")
}

/// The `$PhysicalNames` section (both versions): a surface group per tag, `fluid` for the
/// tetrahedra.
fn physical_names(w: &mut dyn Write, grid: &VolumeMesh) -> io::Result<()> {
    let (tags, volume) = (&grid.surface.tags, grid.cells() > 0);
    writeln!(w, "$PhysicalNames\n{}", tags.len() + volume as usize)?;
    for (k, t) in tags.iter().enumerate() {
        writeln!(w, "2 {} \"{}\"", k + 1, quoted(&t.name))?;
    }
    if volume {
        writeln!(w, "3 {} \"fluid\"", tags.len() + 1)?;
    }
    writeln!(w, "$EndPhysicalNames")
}

/// The cell blocks of a grid: (Gmsh type, cells as node lists), the empty ones left out.
fn cell_blocks(grid: &VolumeMesh) -> Vec<(u8, Vec<&[u32]>)> {
    let blocks: [(u8, Vec<&[u32]>); 3] = [
        (4, grid.tets.iter().map(|c| &c[..]).collect()),
        (7, grid.pyramids.iter().map(|c| &c[..]).collect()),
        (6, grid.prisms.iter().map(|c| &c[..]).collect()),
    ];
    blocks.into_iter().filter(|b| !b.1.is_empty()).collect()
}

/// One element's line: its tag, then its nodes (1-based).
fn element_line(w: &mut dyn Write, tag: usize, nodes: &[u32]) -> io::Result<()> {
    write!(w, "{tag}")?;
    for v in nodes {
        write!(w, " {}", v + 1)?;
    }
    writeln!(w)
}

/// Write format 4.1.
pub fn write_41(w: &mut dyn Write, grid: &VolumeMesh) -> io::Result<()> {
    let s = &grid.surface;
    let nt = s.tags.len();
    let volume = grid.cells() > 0;
    writeln!(w, "$MeshFormat\n4.1 0 8\n$EndMeshFormat")?;
    physical_names(w, grid)?;
    writeln!(w, "$Entities\n0 0 {nt} {}", volume as usize)?;
    for k in 0..nt {
        let pts = s
            .triangles
            .iter()
            .zip(&s.tag_of)
            .filter(|(_, &g)| g as usize == k)
            .flat_map(|(t, _)| t.map(|v| s.points[v as usize]));
        let b = bbox(pts);
        writeln!(w, "{} {:e} {:e} {:e} {:e} {:e} {:e} 1 {} 0", k + 1, b[0], b[1], b[2], b[3], b[4], b[5], k + 1)?;
    }
    if volume {
        let b = bbox(s.points.iter().copied());
        write!(w, "1 {:e} {:e} {:e} {:e} {:e} {:e} 1 {} {}", b[0], b[1], b[2], b[3], b[4], b[5], nt + 1, nt)?;
        for k in 0..nt {
            write!(w, " {}", k + 1)?;
        }
        writeln!(w)?;
    }
    writeln!(w, "$EndEntities")?;
    let on = node_entities(grid);
    let mut blocks: Vec<(u8, u32)> = (1..=nt as u32).map(|k| (2, k)).collect();
    if volume {
        blocks.push((3, 1));
    }
    let members: Vec<Vec<usize>> = {
        let mut m = vec![Vec::new(); blocks.len()];
        for (v, e) in on.iter().enumerate() {
            let b = if e.0 == 2 { e.1 as usize - 1 } else { nt.min(blocks.len().saturating_sub(1)) };
            if let Some(list) = m.get_mut(b) {
                list.push(v);
            }
        }
        m
    };
    let np = s.points.len();
    writeln!(w, "$Nodes\n{} {np} {} {np}", blocks.len(), (np > 0) as usize)?;
    for (b, list) in blocks.iter().zip(&members) {
        writeln!(w, "{} {} 0 {}", b.0, b.1, list.len())?;
        for v in list {
            writeln!(w, "{}", v + 1)?;
        }
        for &v in list {
            let p = s.points[v];
            writeln!(w, "{:e} {:e} {:e}", p.x, p.y, p.z)?;
        }
    }
    writeln!(w, "$EndNodes")?;
    // Element tags: triangles 1.., quadrilaterals next, then the cells block by block; faces
    // are written by tag, each keeping its own number (a reader sorting by tag gets our order).
    let (ntri, nquad) = (s.triangles.len(), grid.quads.len());
    let cells = cell_blocks(grid);
    let quad_tags: Vec<usize> = (0..nt).filter(|&k| grid.quad_tag_of.iter().any(|&g| g as usize == k)).collect();
    let ne = ntri + nquad + grid.cells();
    writeln!(w, "$Elements\n{} {ne} {} {ne}", nt + quad_tags.len() + cells.len(), (ne > 0) as usize)?;
    for k in 0..nt {
        let tris: Vec<usize> = (0..ntri).filter(|&t| s.tag_of[t] as usize == k).collect();
        writeln!(w, "2 {} 2 {}", k + 1, tris.len())?;
        for t in tris {
            element_line(w, t + 1, &s.triangles[t])?;
        }
        if quad_tags.contains(&k) {
            let quads: Vec<usize> = (0..nquad).filter(|&q| grid.quad_tag_of[q] as usize == k).collect();
            writeln!(w, "2 {} 3 {}", k + 1, quads.len())?;
            for q in quads {
                element_line(w, ntri + q + 1, &grid.quads[q])?;
            }
        }
    }
    let mut next = ntri + nquad;
    for (ty, list) in &cells {
        writeln!(w, "3 1 {ty} {}", list.len())?;
        for c in list {
            next += 1;
            element_line(w, next, c)?;
        }
    }
    writeln!(w, "$EndElements")
}

/// Write format 2.2.
pub fn write_22(w: &mut dyn Write, grid: &VolumeMesh) -> io::Result<()> {
    let s = &grid.surface;
    let nt = s.tags.len();
    writeln!(w, "$MeshFormat\n2.2 0 8\n$EndMeshFormat")?;
    physical_names(w, grid)?;
    writeln!(w, "$Nodes\n{}", s.points.len())?;
    for (v, p) in s.points.iter().enumerate() {
        writeln!(w, "{} {:e} {:e} {:e}", v + 1, p.x, p.y, p.z)?;
    }
    writeln!(w, "$EndNodes")?;
    let (ntri, nquad) = (s.triangles.len(), grid.quads.len());
    writeln!(w, "$Elements\n{}", ntri + nquad + grid.cells())?;
    // `tag type 2 physical elementary nodes…`: faces on their tag, cells on the volume nt + 1.
    let mut line = |tag: usize, ty: u8, group: usize, elementary: usize, nodes: &[u32]| -> io::Result<()> {
        write!(w, "{tag} {ty} 2 {group} {elementary}")?;
        for v in nodes {
            write!(w, " {}", v + 1)?;
        }
        writeln!(w)
    };
    for (t, tri) in s.triangles.iter().enumerate() {
        let g = s.tag_of[t] as usize + 1;
        line(t + 1, 2, g, g, tri)?;
    }
    for (q, quad) in grid.quads.iter().enumerate() {
        let g = grid.quad_tag_of[q] as usize + 1;
        line(ntri + q + 1, 3, g, g, quad)?;
    }
    let mut next = ntri + nquad;
    for (ty, list) in cell_blocks(grid) {
        for c in list {
            next += 1;
            line(next, ty, nt + 1, 1, c)?;
        }
    }
    writeln!(w, "$EndElements")
}

/// Nodes per element of the Gmsh types this reader meets.
fn nodes_of(ty: i64) -> Option<usize> {
    Some(match ty {
        15 => 1,
        1 => 2,
        2 | 8 => 3,
        3 | 4 => 4,
        7 => 5,
        6 | 9 => 6,
        5 => 8,
        11 => 10,
        _ => return None,
    })
}

/// What the reader gathers.
#[derive(Default)]
struct Gathered {
    names: HashMap<(i64, i64), String>,
    /// Surface entity → its first physical group (4.1).
    surface_group: HashMap<i64, i64>,
    index: HashMap<u64, u32>,
    points: Vec<Point3>,
    node_tags: Vec<u64>,
    /// (element tag, nodes, id) of triangles and quadrilaterals; (element tag, nodes) of cells.
    triangles: Vec<(u64, [u64; 3], i64)>,
    quads: Vec<(u64, [u64; 4], i64)>,
    tets: Vec<(u64, [u64; 4])>,
    pyramids: Vec<(u64, [u64; 5])>,
    prisms: Vec<(u64, [u64; 6])>,
}

impl Gathered {
    fn node(&mut self, t: &dyn Values, tag: i64, p: Point3) -> Result<(), Bad> {
        let tag = u64::try_from(tag).map_err(|_| t.bad(format!("node tag {tag} is negative")))?;
        if self.index.insert(tag, self.points.len() as u32).is_some() {
            return Err(t.bad(format!("node {tag} is given twice")));
        }
        self.points.push(p);
        self.node_tags.push(tag);
        Ok(())
    }

    fn element(&mut self, t: &dyn Values, tag: i64, ty: i64, nodes: &[i64], id: i64) -> Result<(), Bad> {
        let tag = tag as u64;
        let n = |k: usize| nodes[k] as u64;
        match ty {
            15 | 1 | 8 => {}
            2 => self.triangles.push((tag, [n(0), n(1), n(2)], id)),
            3 => self.quads.push((tag, [n(0), n(1), n(2), n(3)], id)),
            4 => self.tets.push((tag, [n(0), n(1), n(2), n(3)])),
            7 => self.pyramids.push((tag, [n(0), n(1), n(2), n(3), n(4)])),
            6 => self.prisms.push((tag, [n(0), n(1), n(2), n(3), n(4), n(5)])),
            _ => {
                return Err(t.bad(format!(
                    "element {tag} has Gmsh type {ty}: triangles (2), quadrilaterals (3), tetrahedra (4), \
                     pyramids (7) and prisms (6) are read"
                )))
            }
        }
        Ok(())
    }

    fn finish(mut self) -> Result<VolumeMesh, Bad> {
        // Nodes in the order of their tags (4.1 lists them by entity).
        let mut order: Vec<u32> = (0..self.points.len() as u32).collect();
        order.sort_by_key(|&k| self.node_tags[k as usize]);
        self.points = order.iter().map(|&k| self.points[k as usize]).collect();
        for (new, &old) in order.iter().enumerate() {
            self.index.insert(self.node_tags[old as usize], new as u32);
        }
        self.triangles.sort_by_key(|e| e.0);
        self.quads.sort_by_key(|e| e.0);
        self.tets.sort_by_key(|e| e.0);
        self.pyramids.sort_by_key(|e| e.0);
        self.prisms.sort_by_key(|e| e.0);
        let index = &self.index;
        fn mapped<const N: usize>(
            cells: &[(u64, [u64; N])],
            what: &str,
            index: &HashMap<u64, u32>,
        ) -> Result<Vec<[u32; N]>, Bad> {
            cells
                .iter()
                .map(|(e, nodes)| {
                    let mut c = [0u32; N];
                    for k in 0..N {
                        c[k] = index.get(&nodes[k]).copied().ok_or_else(|| {
                            Bad::new(format!("{what} {e} uses node {}, which $Nodes does not give", nodes[k]))
                        })?;
                    }
                    Ok(c)
                })
                .collect()
        }
        let tri_cells: Vec<(u64, [u64; 3])> = self.triangles.iter().map(|&(e, n, _)| (e, n)).collect();
        let quad_cells: Vec<(u64, [u64; 4])> = self.quads.iter().map(|&(e, n, _)| (e, n)).collect();
        let mut ids: Vec<i64> = self.triangles.iter().map(|e| e.2).collect();
        ids.extend(self.quads.iter().map(|e| e.2));
        let parts = super::Parts {
            triangles: mapped(&tri_cells, "triangle", index)?,
            quads: mapped(&quad_cells, "quadrilateral", index)?,
            tets: mapped(&self.tets, "tetrahedron", index)?,
            pyramids: mapped(&self.pyramids, "pyramid", index)?,
            prisms: mapped(&self.prisms, "prism", index)?,
            ids,
            points: std::mem::take(&mut self.points),
        };
        let names = &self.names;
        let name = |id: i64| names.get(&(2, id)).cloned().unwrap_or_else(|| format!("surface {id}"));
        Ok(super::assemble_mixed(parts, &name)?.0)
    }
}

/// The values of a 4.1 section body: ASCII tokens, or binary.
trait Msh: Values {
    /// A `size_t` field (counts and tags): an integer in ASCII, 8 bytes in binary.
    fn size(&mut self, what: &str) -> Result<i64, Bad>;

    /// A `size_t` count: not negative, and room for `n` items of `ints` integers and `reals`
    /// reals in the rest of the file.
    fn size_count(&mut self, ints: u64, reals: u64, what: &str) -> Result<usize, Bad> {
        let n = self.size(what)?;
        if n < 0 {
            return Err(self.bad(format!("{what}: {n} is negative")));
        }
        self.room(n as u64, ints, reals, what)
    }
}

impl Msh for Tokens<'_> {
    fn size(&mut self, what: &str) -> Result<i64, Bad> {
        self.int(what)
    }
}

impl Msh for Binary<'_> {
    fn size(&mut self, what: &str) -> Result<i64, Bad> {
        let v = self.u64(what)?;
        i64::try_from(v).map_err(|_| self.bad(format!("{what}: {v} is too large")))
    }
}

/// `$Entities` (4.1): the first physical group of every surface entity.
fn entities(t: &mut dyn Msh, g: &mut Gathered) -> Result<(), Bad> {
    let counts = [t.size("points")?, t.size("curves")?, t.size("surfaces")?, t.size("volumes")?];
    for (dim, &n) in counts.iter().enumerate() {
        let n = t.room(n.max(0) as u64, 4, 0, "entities")?;
        for _ in 0..n {
            let tag = t.int("an entity tag")?;
            for _ in 0..if dim == 0 { 3 } else { 6 } {
                t.real("an entity's bounding box")?;
            }
            let np = t.size_count(1, 0, "the number of physical tags")?;
            let groups: Vec<i64> = (0..np).map(|_| t.int("a physical tag")).collect::<Result<_, _>>()?;
            if dim == 2 {
                if let Some(&first) = groups.first() {
                    g.surface_group.insert(tag, first);
                }
            }
            if dim > 0 {
                let nb = t.size_count(1, 0, "the number of bounding entities")?;
                for _ in 0..nb {
                    t.int("a bounding entity")?;
                }
            }
        }
    }
    Ok(())
}

/// `$Nodes` (4.1): blocks of node tags, then their coordinates.
fn nodes(t: &mut dyn Msh, g: &mut Gathered) -> Result<(), Bad> {
    let blocks = t.size_count(4, 0, "the number of node blocks")?;
    let total = t.size("the number of nodes")?;
    t.room(total.max(0) as u64, 1, 3, "the number of nodes")?;
    t.size("the smallest node tag")?;
    t.size("the largest node tag")?;
    for _ in 0..blocks {
        t.int("the block's entity dimension")?;
        t.int("the block's entity tag")?;
        if t.int("the parametric flag")? != 0 {
            return Err(t.bad("parametric nodes are not read".into()));
        }
        let n = t.size_count(1, 3, "the block's node count")?;
        let tags: Vec<i64> = (0..n).map(|_| t.size("a node tag")).collect::<Result<_, _>>()?;
        for tag in tags {
            let p = Point3::new(t.real("x")?, t.real("y")?, t.real("z")?);
            g.node(t, tag, p)?;
        }
    }
    Ok(())
}

/// `$Elements` (4.1): blocks of one type on one entity; faces take the entity's group.
fn elements(t: &mut dyn Msh, g: &mut Gathered) -> Result<(), Bad> {
    let blocks = t.size_count(4, 0, "the number of element blocks")?;
    t.size("the number of elements")?;
    t.size("the smallest element tag")?;
    t.size("the largest element tag")?;
    for _ in 0..blocks {
        let dim = t.int("the block's entity dimension")?;
        let entity = t.int("the block's entity tag")?;
        let ty = t.int("the block's element type")?;
        let k = nodes_of(ty).ok_or_else(|| t.bad(format!("unknown Gmsh element type {ty}")))?;
        let n = t.size_count(1 + k as u64, 0, "the block's element count")?;
        let id = if dim == 2 { g.surface_group.get(&entity).copied().unwrap_or(entity) } else { 0 };
        let mut nodes = vec![0i64; k];
        for _ in 0..n {
            let tag = t.size("an element tag")?;
            for x in nodes.iter_mut() {
                *x = t.size("an element's node")?;
            }
            g.element(t, tag, ty, &nodes, id)?;
        }
    }
    Ok(())
}

/// Read a `.msh` (4.1 ASCII or binary, 2.2 ASCII).
pub fn read(bytes: &[u8]) -> Result<VolumeMesh, Bad> {
    let mut t = Tokens::new(bytes);
    t.expect("$MeshFormat")?;
    let version = t.word("the format version")?;
    let binary = t.int("the file type")?;
    let size = t.int("the data size")?;
    let v4 = match version {
        "4.1" => true,
        v if v.starts_with("2.") => false,
        v => return Err(Bad::at(t.line(), format!("format version {}: only 4.1 and 2.2 are read", clip(v)))),
    };
    // Binary: the byte order from the integer 1 on the next line.
    let big = match binary {
        0 => None,
        1 if !v4 => return Err(Bad::at(t.line(), "a binary 2.2 .msh: binary files are read in format 4.1")),
        1 if size != 8 => {
            return Err(Bad::at(t.line(), format!("data size {size}: binary .msh files are read with 8-byte size_t")))
        }
        1 => {
            t.rest_of_line();
            let one: [u8; 4] = t.rest().get(..4).and_then(|b| b.try_into().ok()).unwrap_or_default();
            t.advance(4);
            match (i32::from_le_bytes(one), i32::from_be_bytes(one)) {
                (1, _) => Some(false),
                (_, 1) => Some(true),
                _ => return Err(Bad::at(t.line(), "a binary .msh without the integer 1 that tells its byte order")),
            }
        }
        b => return Err(Bad::at(t.line(), format!("file type {b}: 0 (ASCII) or 1 (binary)"))),
    };
    t.skip_past("$EndMeshFormat")?;
    // A 4.1 section body, ASCII or binary, then its end line.
    let body =
        |t: &mut Tokens, end: &str, g: &mut Gathered, f: &dyn Fn(&mut dyn Msh, &mut Gathered) -> Result<(), Bad>| {
            match big {
                None => f(t, g)?,
                Some(big) => {
                    t.rest_of_line();
                    let mut b = Binary::new(t.rest(), big);
                    f(&mut b, g)?;
                    t.advance(b.consumed());
                }
            }
            t.expect(end)
        };
    let mut g = Gathered::default();
    while let Some(section) = t.next_token() {
        match section {
            "$PhysicalNames" => {
                let n = count(&mut t, 3, 0, "the number of physical names")?;
                for _ in 0..n {
                    let dim = t.int("a physical group's dimension")?;
                    let tag = t.int("a physical group's tag")?;
                    let name = t.rest_of_line().trim_matches('"').to_string();
                    g.names.insert((dim, tag), name);
                }
                t.expect("$EndPhysicalNames")?;
            }
            "$Entities" if v4 => body(&mut t, "$EndEntities", &mut g, &entities)?,
            "$Nodes" if v4 => body(&mut t, "$EndNodes", &mut g, &nodes)?,
            "$Elements" if v4 => body(&mut t, "$EndElements", &mut g, &elements)?,
            "$Nodes" => {
                let n = count(&mut t, 1, 3, "the number of nodes")?;
                for _ in 0..n {
                    let tag = t.int("a node tag")?;
                    let p = Point3::new(t.real("x")?, t.real("y")?, t.real("z")?);
                    g.node(&t, tag, p)?;
                }
                t.expect("$EndNodes")?;
            }
            "$Elements" => {
                let n = count(&mut t, 4, 0, "the number of elements")?;
                let mut nodes = Vec::new();
                for _ in 0..n {
                    let tag = t.int("an element tag")?;
                    let ty = t.int("an element type")?;
                    let k = nodes_of(ty).ok_or_else(|| t.bad(format!("unknown Gmsh element type {ty}")))?;
                    let ntags = count(&mut t, 1, 0, "the element's tag count")?;
                    let tags: Vec<i64> = (0..ntags).map(|_| t.int("an element's tag")).collect::<Result<_, _>>()?;
                    nodes.clear();
                    for _ in 0..k {
                        nodes.push(t.int("an element's node")?);
                    }
                    g.element(&t, tag, ty, &nodes, tags.first().copied().unwrap_or(0))?;
                }
                t.expect("$EndElements")?;
            }
            s if s.starts_with('$') => {
                // A section this reader does not need ($Periodic, $NodeData, …).
                let end = format!("$End{}", &s[1..]);
                t.skip_past(&end)?;
            }
            other => {
                return Err(Bad::at(t.line(), format!("expected a section such as `$Nodes`, found `{}`", clip(other))))
            }
        }
    }
    if g.points.is_empty() {
        return Err(Bad::new("the file has no $Nodes section"));
    }
    g.finish()
}
