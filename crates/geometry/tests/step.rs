//! The STEP reader: the public files in cad/ against Open CASCADE's figures and the same models'
//! IGES files, files this test writes with known answers (a box, a cylinder, rational patches),
//! and broken files, each refused naming its line and instance.

use std::collections::HashMap;
use std::f64::consts::PI;

use geometry::brep::face_area;
use geometry::step::{read, read_file};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn the_public_step_files_read_as_open_cascade_reads_them() {
    for name in ["hemisph-cyl.stp", "cube_filet.stp", "onera-m6-sharp-te.stp", "Block.stp", "seam-cylinder-in-box.stp"]
    {
        let m = read_file(&testdata::cad(name)).unwrap_or_else(|e| panic!("{e}")).model;
        let occ = testdata::reference(name);
        assert_eq!(m.faces.len(), occ.faces.len(), "{name}: faces");
        assert_eq!(m.units, "MM", "{name}");
        let area: f64 = m.faces.iter().map(face_area).sum();
        // OCC's own quadrature is good to about 1e-6 on trimmed faces.
        assert!(rel(area, occ.area) < 1e-5, "{name}: area {area} against OCC's {}", occ.area);
        let closed: Vec<_> = m.shells.iter().filter(|s| s.closed).collect();
        assert_eq!(closed.len(), occ.solid_volumes.len(), "{name}: closed shells {:?}", m.open_edges());
        for (s, v) in closed.iter().zip(&occ.solid_volumes) {
            assert!(rel(s.volume, *v) < 1e-5, "{name}: volume {} against OCC's {v}", s.volume);
        }
    }
}

#[test]
fn the_m6_as_step_and_as_iges_is_one_model() {
    let step = read_file(&testdata::cad("onera-m6-sharp-te.stp")).unwrap().model;
    // The IGES file's own trimming curves bound areas up to 4e-6 apart from its model curves'
    // (tests/iges.rs); the STEP faces are trimmed by their model curves, so compare with those.
    let iges = geometry::iges::read_file_with(
        &testdata::cad("onera-m6-sharp-te.igs"),
        geometry::iges::ReadOptions { reproject_trims: true, ..Default::default() },
    )
    .unwrap()
    .model;
    assert_eq!(step.faces.len(), iges.faces.len());
    // Face by face on the same side of the symmetry plane y = 0: the far-field hemisphere's
    // boundary is one great circle through its poles, which leaves the side to its loop's
    // direction (its patch once covered y < 0, with the same area).
    for (k, (s, i)) in step.faces.iter().zip(&iges.faces).enumerate() {
        let (bs, bi) = (s.surface.bbox(), i.surface.bbox());
        let size = (bi.max - bi.min).norm();
        assert!(
            (bs.min.y - bi.min.y).abs() < 0.1 * size && (bs.max.y - bi.max.y).abs() < 0.1 * size,
            "face {}: {bs:?} against {bi:?}",
            k + 1
        );
    }
    let names = |m: &geometry::Model| m.tags.iter().map(|t| t.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&step), names(&iges));
    let sorted = |m: &geometry::Model| {
        let mut a: Vec<f64> = m.faces.iter().map(face_area).collect();
        a.sort_by(f64::total_cmp);
        a
    };
    let (a, b) = (sorted(&step), sorted(&iges));
    let total: f64 = b.iter().sum();
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-8 * total, "face areas {x} and {y}");
    }
    assert!(rel(a.iter().sum(), total) < 1e-8);
    // The far field is a true sphere in the STEP file and the revolution of a degree-10 meridian
    // (1.6e-3 off the sphere) in the IGES file: their volumes differ by 6e-8.
    let (vs, vi) = (step.shells[0].volume, iges.shells[0].volume);
    assert!(step.shells[0].closed && rel(vs, vi) < 1e-7, "{vs} vs {vi}");
}

/// A STEP file of `data` lines (one instance each), with a millimetre context.
fn file(data: &[String]) -> String {
    let mut s = String::from(
        "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION((''),'2;1');\nFILE_SCHEMA(('AUTOMOTIVE_DESIGN'));\nENDSEC;\nDATA;\n",
    );
    s += "#1=(LENGTH_UNIT()NAMED_UNIT(*)SI_UNIT(.MILLI.,.METRE.));\n#2=(NAMED_UNIT(*)PLANE_ANGLE_UNIT()SI_UNIT($,.RADIAN.));\n";
    s += "#3=UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-07),#1,'distance_accuracy_value','');\n";
    s += "#4=(GEOMETRIC_REPRESENTATION_CONTEXT(3)GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT((#3))GLOBAL_UNIT_ASSIGNED_CONTEXT((#1,#2))REPRESENTATION_CONTEXT('',''));\n";
    for l in data {
        s += l;
        s.push('\n');
    }
    s + "ENDSEC;\nEND-ISO-10303-21;\n"
}

/// Writes STEP instances from #10 on.
#[derive(Default)]
struct Writer {
    lines: Vec<String>,
    edges: HashMap<(usize, usize), usize>,
    vertices: Vec<usize>,
}

impl Writer {
    fn add(&mut self, body: String) -> usize {
        let id = 10 + self.lines.len();
        self.lines.push(format!("#{id}={body};"));
        id
    }
    fn point(&mut self, p: [f64; 3]) -> usize {
        self.add(format!("CARTESIAN_POINT('',({:?},{:?},{:?}))", p[0], p[1], p[2]))
    }
    fn direction(&mut self, d: [f64; 3]) -> usize {
        self.add(format!("DIRECTION('',({:?},{:?},{:?}))", d[0], d[1], d[2]))
    }
    fn placement(&mut self, o: [f64; 3], z: [f64; 3], x: [f64; 3]) -> usize {
        let (o, z, x) = (self.point(o), self.direction(z), self.direction(x));
        self.add(format!("AXIS2_PLACEMENT_3D('',#{o},#{z},#{x})"))
    }
    /// A straight edge between vertices a and b (made once; the second use is reversed).
    fn line_edge(&mut self, pts: &[[f64; 3]], a: usize, b: usize) -> String {
        let key = (a.min(b), a.max(b));
        let id = match self.edges.get(&key) {
            Some(&id) => id,
            None => {
                let (p, q) = (pts[key.0], pts[key.1]);
                let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let (pp, dd) = (self.point(p), self.direction([d[0] / n, d[1] / n, d[2] / n]));
                let v = self.add(format!("VECTOR('',#{dd},{n:?})"));
                let line = self.add(format!("LINE('',#{pp},#{v})"));
                let (va, vb) = (self.vertices[key.0], self.vertices[key.1]);
                let id = self.add(format!("EDGE_CURVE('',#{va},#{vb},#{line},.T.)"));
                self.edges.insert(key, id);
                id
            }
        };
        let o = self.add(format!("ORIENTED_EDGE('',*,*,#{id},{})", if a < b { ".T." } else { ".F." }));
        format!("#{o}")
    }
}

/// The box [0, a] × [0, b] × [0, c] as a closed shell of six planes.
fn box_file(size: [f64; 3]) -> String {
    let mut w = Writer::default();
    let shell = box_shell(&mut w, [0.0; 3], size);
    w.add(format!("MANIFOLD_SOLID_BREP('',#{shell})"));
    file(&w.lines)
}

/// The box from `o` of sides `size` as a CLOSED_SHELL of six planes, its faces turned out;
/// returns the shell's id.
fn box_shell(w: &mut Writer, o: [f64; 3], size: [f64; 3]) -> usize {
    box_shell_with(w, o, size, 0.0, true)
}

/// [`box_shell`] with its top face's plane lifted by `lift` off the top edges, and with its
/// faces sharing their edges or (`share_edges` false) each face writing its own four.
fn box_shell_with(w: &mut Writer, o: [f64; 3], size: [f64; 3], lift: f64, share_edges: bool) -> usize {
    w.edges.clear();
    w.vertices.clear();
    let pts: Vec<[f64; 3]> = (0..8)
        .map(|k| {
            let bit = |i: usize| ((k >> i) & 1) as f64;
            [o[0] + size[0] * bit(0), o[1] + size[1] * bit(1), o[2] + size[2] * bit(2)]
        })
        .collect();
    for p in &pts {
        let pp = w.point(*p);
        let v = w.add(format!("VERTEX_POINT('',#{pp})"));
        w.vertices.push(v);
    }
    // Each face's corners counter-clockwise seen from outside, and its outward normal.
    let faces: [([usize; 4], [f64; 3]); 6] = [
        ([0, 2, 3, 1], [0.0, 0.0, -1.0]),
        ([4, 5, 7, 6], [0.0, 0.0, 1.0]),
        ([0, 1, 5, 4], [0.0, -1.0, 0.0]),
        ([2, 6, 7, 3], [0.0, 1.0, 0.0]),
        ([0, 4, 6, 2], [-1.0, 0.0, 0.0]),
        ([1, 3, 7, 5], [1.0, 0.0, 0.0]),
    ];
    let mut ids = Vec::new();
    for (c, n) in faces {
        if !share_edges {
            w.edges.clear();
        }
        let edges: Vec<String> = (0..4).map(|k| w.line_edge(&pts, c[k], c[(k + 1) % 4])).collect();
        let lp = w.add(format!("EDGE_LOOP('',({}))", edges.join(",")));
        let bound = w.add(format!("FACE_OUTER_BOUND('',#{lp},.T.)"));
        let x = if n[0] == 0.0 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
        let mut at = pts[c[0]];
        if n[2] > 0.0 {
            at[2] += lift;
        }
        let pl = w.placement(at, n, x);
        let plane = w.add(format!("PLANE('',#{pl})"));
        ids.push(format!("#{}", w.add(format!("ADVANCED_FACE('',(#{bound}),#{plane},.T.)"))));
    }
    w.add(format!("CLOSED_SHELL('',({}))", ids.join(",")))
}

#[test]
fn a_box_written_here_is_closed_with_its_area_and_volume() {
    let m = read(&box_file([1.0, 2.0, 3.0])).unwrap().model;
    assert_eq!((m.faces.len(), m.edges.len()), (6, 12));
    let area: f64 = m.faces.iter().map(face_area).sum();
    assert!(rel(area, 22.0) < 1e-12, "{area}");
    assert!(m.shells.len() == 1 && m.shells[0].closed, "{:?}", m.open_edges());
    assert!(rel(m.shells[0].volume, 6.0) < 1e-12, "{}", m.shells[0].volume);
    assert_eq!(m.units, "MM");
}

/// The file's topology is the model's: a top face written 1e-4 off its edges — a thousand
/// times the file's uncertainty, beyond what sewing matches — still shares them with the sides,
/// and the box is closed. A box whose faces share no edge (a bag of faces) is sewn instead.
#[test]
fn a_files_shared_edges_are_shared_and_a_bag_of_faces_is_sewn() {
    for (lift, share) in [(1e-4, true), (0.0, false)] {
        let mut w = Writer::default();
        let shell = box_shell_with(&mut w, [0.0; 3], [1.0, 2.0, 3.0], lift, share);
        w.add(format!("MANIFOLD_SOLID_BREP('',#{shell})"));
        let m = read(&file(&w.lines)).unwrap_or_else(|e| panic!("{e}")).model;
        assert_eq!((m.faces.len(), m.edges.len(), m.vertices.len()), (6, 12, 8), "lift {lift}, shared {share}");
        assert!(m.shells.len() == 1 && m.shells[0].closed, "lift {lift}: {:?}", m.open_edges());
        // (1/3)∮ x·n dA: the lifted top adds (1/3)·lift·(its area 2), the sides are unchanged.
        let volume = 6.0 + 2.0 * lift / 3.0;
        assert!(rel(m.shells[0].volume, volume) < 1e-9, "lift {lift}: volume {}", m.shells[0].volume);
        if lift > 0.0 {
            assert!(m.notes.iter().any(|n| n.contains("off its plane")), "{:?}", m.notes);
        }
    }
    // Without the file's edges the lifted top is left open: the test above is the file's doing.
    let mut w = Writer::default();
    let shell = box_shell_with(&mut w, [0.0; 3], [1.0, 2.0, 3.0], 1e-4, false);
    w.add(format!("MANIFOLD_SOLID_BREP('',#{shell})"));
    let m = read(&file(&w.lines)).unwrap().model;
    assert!(!m.shells.iter().any(|s| s.closed && s.faces.len() == 6), "{:?}", m.shells);
}

/// The triangle (0,0)–(1,0)–(0,1) on the bilinear B-spline patch S(u, v) = (u, v, 0), its
/// diagonal a SURFACE_CURVE whose PCURVE runs from (`u`, 0) towards (−1, `slope`) in (u, v).
fn pcurve_triangle_file(u: f64, slope: f64) -> String {
    let mut w = Writer::default();
    let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    for p in pts {
        let pp = w.point(p);
        let v = w.add(format!("VERTEX_POINT('',#{pp})"));
        w.vertices.push(v);
    }
    let c: Vec<usize> = [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]].map(|p| w.point(p)).into();
    let surface = w.add(format!(
        "B_SPLINE_SURFACE_WITH_KNOTS('',1,1,((#{},#{}),(#{},#{})),.UNSPECIFIED.,.F.,.F.,.F.,(2,2),(2,2),(0.,1.),(0.,1.),.UNSPECIFIED.)",
        c[0], c[1], c[2], c[3]
    ));
    let p3 = w.point([1.0, 0.0, 0.0]);
    let d3 = w.direction([-1.0, 1.0, 0.0]);
    let v3 = w.add(format!("VECTOR('',#{d3},{:?})", 2f64.sqrt()));
    let line3 = w.add(format!("LINE('',#{p3},#{v3})"));
    let p2 = w.add(format!("CARTESIAN_POINT('',({u:?},0.))"));
    let d2 = w.add(format!("DIRECTION('',(-1.,{slope:?}))"));
    let v2 = w.add(format!("VECTOR('',#{d2},1.)"));
    let line2 = w.add(format!("LINE('',#{p2},#{v2})"));
    let ctx = w.add(
        "(GEOMETRIC_REPRESENTATION_CONTEXT(2)PARAMETRIC_REPRESENTATION_CONTEXT()REPRESENTATION_CONTEXT('2D SPACE',''))"
            .into(),
    );
    let rep = w.add(format!("DEFINITIONAL_REPRESENTATION('',(#{line2}),#{ctx})"));
    let pc = w.add(format!("PCURVE('',#{surface},#{rep})"));
    let sc = w.add(format!("SURFACE_CURVE('',#{line3},(#{pc}),.PCURVE_S1.)"));
    let (v1, v2) = (w.vertices[1], w.vertices[2]);
    let diagonal = w.add(format!("EDGE_CURVE('',#{v1},#{v2},#{sc},.T.)"));
    let a = w.line_edge(&pts, 0, 1);
    let b = w.add(format!("ORIENTED_EDGE('',*,*,#{diagonal},.T.)"));
    let c2 = w.line_edge(&pts, 2, 0);
    let lp = w.add(format!("EDGE_LOOP('',({a},#{b},{c2}))"));
    let bound = w.add(format!("FACE_OUTER_BOUND('',#{lp},.T.)"));
    let f = w.add(format!("ADVANCED_FACE('',(#{bound}),#{surface},.T.)"));
    w.add(format!("OPEN_SHELL('',(#{f}))"));
    file(&w.lines)
}

/// A B-spline face's PCURVE is its trimming curve as the file writes it (the diagonal's is a
/// segment, where projection fits cubics); one whose image is not the edge is not taken, and
/// the edge is projected; nor is one far outside the patch's domain (a fuzzed file's, which
/// once panicked evaluating the patch there).
#[test]
fn a_bspline_face_keeps_the_files_pcurve_where_it_is_the_edge() {
    for (u, slope, given) in [(1.0, 1.0, true), (1.0, 0.5, false), (2147483647.0, 1.0, false)] {
        let m = read(&pcurve_triangle_file(u, slope)).unwrap_or_else(|e| panic!("{e}")).model;
        let f = &m.faces[0];
        assert!(rel(face_area(f), 0.5) < 1e-12, "slope {slope}: area {}", face_area(f));
        let diagonal = f.loops[0]
            .coedges
            .iter()
            .find(|ce| {
                let (a, b) = ce.pcurve.ends();
                (a.x - b.x).abs() > 0.5 && (a.y - b.y).abs() > 0.5
            })
            .expect("the diagonal");
        assert_eq!(diagonal.pcurve.degree() == 1, given, "slope {slope}: degree {}", diagonal.pcurve.degree());
    }
}

/// The fuzzer's finding: one control point of an M6 PCURVE moved to u = 2³¹ − 1, far outside its
/// wing patch, where evaluating the patch had panicked. The PCURVE is not taken, the edge is
/// projected, and the model is the file's.
#[test]
fn a_pcurve_far_outside_its_patch_is_projected_instead() {
    let text = std::fs::read_to_string(testdata::cad("onera-m6-sharp-te.stp")).unwrap();
    let line = "#2250 = CARTESIAN_POINT('',(1.,0.524402001444));";
    assert!(text.contains(line), "the file changed");
    let m = read(&text.replace(line, "#2250 = CARTESIAN_POINT('',(2147483647,0.524402001444));")).unwrap().model;
    assert_eq!(m.faces.len(), 12);
    assert!(m.shells[0].closed, "{:?}", m.open_edges());
    // The second finding: a wing point moved and a PCURVE point at u = 2³², where a patch's
    // weights summed to zero and curvo's evaluation panicked; the file reads (the surface's
    // point there is NaN, no point).
    let (a, b) = (
        "#1310 = CARTESIAN_POINT('',(0.989383044171,1.476017976116,\n    2.600754526591E-02));",
        "#1861 = CARTESIAN_POINT('',(3.175581409347E-10,0.111068908842));",
    );
    let unix = text.replace("\r\n", "\n");
    assert!(unix.contains(a) && unix.contains(b), "the file changed");
    let mutated = unix
        .replace(a, "#1310 = CARTESIAN_POINT('',(0.989383044171,1.476017976116,\n    2.0));")
        .replace(b, "#1861 = CARTESIAN_POINT('',(4294967296,0.111068908842));");
    assert!(read(&mutated).is_ok());
}

/// A cylinder of radius r from z = 0 to z = h: two half side faces on one CYLINDRICAL_SURFACE
/// (bounded by two seam lines and half circles, one of which crosses the circle's start), and two
/// flat caps bounded by the two circles' halves.
fn cylinder_file(r: f64, h: f64, start_deg: f64) -> String {
    let mut w = Writer::default();
    let a0 = start_deg.to_radians();
    // Vertices at angles a0 and a0 + π on each circle.
    let at = |a: f64, z: f64| [r * a.cos(), r * a.sin(), z];
    let pts = [at(a0, 0.0), at(a0 + PI, 0.0), at(a0, h), at(a0 + PI, h)];
    for p in pts {
        let pp = w.point(p);
        let v = w.add(format!("VERTEX_POINT('',#{pp})"));
        w.vertices.push(v);
    }
    let axis = [0.0, 0.0, 1.0];
    let mut circles = Vec::new();
    for z in [0.0, h] {
        let pl = w.placement([0.0, 0.0, z], axis, [1.0, 0.0, 0.0]);
        circles.push(w.add(format!("CIRCLE('',#{pl},{r:?})")));
    }
    // Half-circle edges: 0 → 1 and 1 → 0 on each circle, counter-clockwise about z.
    let mut half = HashMap::new();
    for (k, &c) in circles.iter().enumerate() {
        let (p, q) = (w.vertices[2 * k], w.vertices[2 * k + 1]);
        half.insert((k, 0), w.add(format!("EDGE_CURVE('',#{p},#{q},#{c},.T.)")));
        half.insert((k, 1), w.add(format!("EDGE_CURVE('',#{q},#{p},#{c},.T.)")));
    }
    let oe = |w: &mut Writer, e: usize, fwd: bool| {
        let id = w.add(format!("ORIENTED_EDGE('',*,*,#{e},{})", if fwd { ".T." } else { ".F." }));
        format!("#{id}")
    };
    let pl = w.placement([0.0, 0.0, 0.0], axis, [1.0, 0.0, 0.0]);
    let surf = w.add(format!("CYLINDRICAL_SURFACE('',#{pl},{r:?})"));
    let mut faces = Vec::new();
    for k in 0..2 {
        // Side half k: bottom half k forward, seam up, top half k backward, seam down.
        let bottom = oe(&mut w, half[&(0, k)], true);
        let up = w.line_edge(&pts, 1 - k, 3 - k);
        let top = oe(&mut w, half[&(1, k)], false);
        let down = w.line_edge(&pts, 2 + k, k);
        let lp = w.add(format!("EDGE_LOOP('',({bottom},{up},{top},{down}))"));
        let b = w.add(format!("FACE_OUTER_BOUND('',#{lp},.T.)"));
        faces.push(format!("#{}", w.add(format!("ADVANCED_FACE('',(#{b}),#{surf},.T.)"))));
    }
    for (k, z) in [(0, 0.0), (1, h)] {
        let (e0, e1) = (half[&(k, 0)], half[&(k, 1)]);
        let (a, b) = (oe(&mut w, e0, true), oe(&mut w, e1, true));
        let lp = w.add(format!("EDGE_LOOP('',({a},{b}))"));
        // The bottom cap faces −z: its loop runs clockwise seen from outside.
        let bound = w.add(format!("FACE_BOUND('',#{lp},{})", if k == 0 { ".F." } else { ".T." }));
        let n = if k == 0 { [0.0, 0.0, -1.0] } else { axis };
        let pl = w.placement([0.0, 0.0, z], n, [1.0, 0.0, 0.0]);
        let plane = w.add(format!("PLANE('',#{pl})"));
        faces.push(format!("#{}", w.add(format!("ADVANCED_FACE('',(#{bound}),#{plane},.T.)"))));
    }
    let shell = w.add(format!("CLOSED_SHELL('',({}))", faces.join(",")));
    w.add(format!("MANIFOLD_SOLID_BREP('',#{shell})"));
    file(&w.lines)
}

#[test]
fn a_cylinder_of_circles_and_a_cylindrical_surface_is_exact() {
    for start in [0.0, 30.0, 200.0] {
        let m = read(&cylinder_file(2.0, 3.0, start)).unwrap_or_else(|e| panic!("{e}")).model;
        assert_eq!(m.faces.len(), 4);
        let area: f64 = m.faces.iter().map(face_area).sum();
        let exact = 2.0 * PI * 2.0 * 3.0 + 2.0 * PI * 4.0;
        assert!(rel(area, exact) < 1e-10, "start {start}°: {area} vs {exact}");
        assert!(m.shells[0].closed, "start {start}°: {:?}", m.open_edges());
        assert!(rel(m.shells[0].volume, PI * 4.0 * 3.0) < 1e-10, "start {start}°: {}", m.shells[0].volume);
    }
}

/// A lune of the sphere of radius `r` about z, from angle `a0` counter-clockwise to `a1`
/// (degrees): one face bounded by two meridian half-circles from pole to pole, its loop with
/// the face on its left seen from outside (up the meridian at a1, down the one at a0).
fn lune_file(r: f64, a0: f64, a1: f64) -> String {
    let mut w = Writer::default();
    let (south, north) = (w.point([0.0, 0.0, -r]), w.point([0.0, 0.0, r]));
    let (vs, vn) = (w.add(format!("VERTEX_POINT('',#{south})")), w.add(format!("VERTEX_POINT('',#{north})")));
    // The meridian at angle a: a circle in the plane of z and radial(a), from the south pole
    // (its x axis −z) through the equator at a (its y axis) to the north pole.
    let meridian = |w: &mut Writer, deg: f64| {
        let a = deg.to_radians();
        let pl = w.placement([0.0; 3], [a.sin(), -a.cos(), 0.0], [0.0, 0.0, -1.0]);
        let c = w.add(format!("CIRCLE('',#{pl},{r:?})"));
        w.add(format!("EDGE_CURVE('',#{vs},#{vn},#{c},.T.)"))
    };
    let (e0, e1) = (meridian(&mut w, a0), meridian(&mut w, a1));
    let up = w.add(format!("ORIENTED_EDGE('',*,*,#{e1},.T.)"));
    let down = w.add(format!("ORIENTED_EDGE('',*,*,#{e0},.F.)"));
    let lp = w.add(format!("EDGE_LOOP('',(#{up},#{down}))"));
    let b = w.add(format!("FACE_OUTER_BOUND('',#{lp},.T.)"));
    let pl = w.placement([0.0; 3], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
    let sphere = w.add(format!("SPHERICAL_SURFACE('',#{pl},{r:?})"));
    let f = w.add(format!("ADVANCED_FACE('',(#{b}),#{sphere},.T.)"));
    w.add(format!("OPEN_SHELL('',(#{f}))"));
    file(&w.lines)
}

/// A face's boundary may leave the side of an analytic surface it lies on open: two meridians
/// leave two gaps, equal for a hemisphere (the M6 far field). The loop's direction decides:
/// each lune's area is 2αr² for its own angle α, and its patch covers its middle meridian,
/// not the opposite one.
#[test]
fn a_lune_of_a_sphere_lies_on_the_side_its_loop_bounds() {
    let r = 2.0;
    for (a0, a1) in [(90.0, 270.0), (270.0, 450.0), (0.0, 180.0), (30.0, 330.0), (330.0, 390.0), (-10.0, 80.0)] {
        let m = read(&lune_file(r, a0, a1)).unwrap_or_else(|e| panic!("{a0}..{a1}: {e}")).model;
        let alpha = (a1 - a0) * PI / 180.0;
        let area = face_area(&m.faces[0]);
        assert!(rel(area, 2.0 * alpha * r * r) < 1e-12, "{a0}..{a1}: area {area} against {}", 2.0 * alpha * r * r);
        let mid = 0.5 * (a0 + a1) * PI / 180.0;
        let b = m.faces[0].surface.bbox();
        let inside = |p: [f64; 3]| (0..3).all(|k| p[k] >= b.min[k] - 1e-12 && p[k] <= b.max[k] + 1e-12);
        assert!(inside([r * mid.cos(), r * mid.sin(), 0.0]), "{a0}..{a1}: patch {b:?}");
        if alpha <= PI + 1e-9 {
            assert!(!inside([-r * mid.cos(), -r * mid.sin(), 0.0]), "{a0}..{a1}: patch {b:?} holds the far side");
        }
    }
}

/// A full cylinder of radius r and height h about z as most exporters write it: the side one
/// face whose loop runs round the bottom circle, up the seam edge, back round the top circle
/// and down the seam again; the circles start (and the seam stands) at `seam_deg`, and the
/// caps are bounded by the circles alone. With `seam = false` the side is bounded by the two
/// circles as two loops and no seam edge.
fn seam_cylinder_file(r: f64, h: f64, seam_deg: f64, seam: bool) -> String {
    let mut w = Writer::default();
    let a = seam_deg.to_radians();
    let (x, y) = (r * a.cos(), r * a.sin());
    let v0 = w.point([x, y, 0.0]);
    let v0 = w.add(format!("VERTEX_POINT('',#{v0})"));
    let v1 = w.point([x, y, h]);
    let v1 = w.add(format!("VERTEX_POINT('',#{v1})"));
    let circle = |w: &mut Writer, z: f64, v: usize| {
        let pl = w.placement([0.0, 0.0, z], [0.0, 0.0, 1.0], [a.cos(), a.sin(), 0.0]);
        let c = w.add(format!("CIRCLE('',#{pl},{r:?})"));
        w.add(format!("EDGE_CURVE('',#{v},#{v},#{c},.T.)"))
    };
    let (bottom, top) = (circle(&mut w, 0.0, v0), circle(&mut w, h, v1));
    let oe = |w: &mut Writer, e: usize, fwd: bool| {
        w.add(format!("ORIENTED_EDGE('',*,*,#{e},{})", if fwd { ".T." } else { ".F." }))
    };
    let pl = w.placement([0.0; 3], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
    let surface = w.add(format!("CYLINDRICAL_SURFACE('',#{pl},{r:?})"));
    let side_bounds = if seam {
        let p = w.point([x, y, 0.0]);
        let d = w.direction([0.0, 0.0, 1.0]);
        let v = w.add(format!("VECTOR('',#{d},1.)"));
        let line = w.add(format!("LINE('',#{p},#{v})"));
        let seam = w.add(format!("EDGE_CURVE('',#{v0},#{v1},#{line},.T.)"));
        let edges = [oe(&mut w, bottom, true), oe(&mut w, seam, true), oe(&mut w, top, false), oe(&mut w, seam, false)];
        let lp = w.add(format!("EDGE_LOOP('',(#{},#{},#{},#{}))", edges[0], edges[1], edges[2], edges[3]));
        format!("#{}", w.add(format!("FACE_OUTER_BOUND('',#{lp},.T.)")))
    } else {
        let (eb, et) = (oe(&mut w, bottom, true), oe(&mut w, top, false));
        let (lb, lt) = (w.add(format!("EDGE_LOOP('',(#{eb}))")), w.add(format!("EDGE_LOOP('',(#{et}))")));
        let b = w.add(format!("FACE_OUTER_BOUND('',#{lb},.T.)"));
        let t = w.add(format!("FACE_BOUND('',#{lt},.T.)"));
        format!("#{b},#{t}")
    };
    let side = w.add(format!("ADVANCED_FACE('',({side_bounds}),#{surface},.T.)"));
    let mut faces = vec![side];
    for (z, e, n) in [(0.0, bottom, -1.0), (h, top, 1.0)] {
        let edge = oe(&mut w, e, n > 0.0);
        let lp = w.add(format!("EDGE_LOOP('',(#{edge}))"));
        let b = w.add(format!("FACE_OUTER_BOUND('',#{lp},.T.)"));
        let pl = w.placement([0.0, 0.0, z], [0.0, 0.0, n], [1.0, 0.0, 0.0]);
        let plane = w.add(format!("PLANE('',#{pl})"));
        faces.push(w.add(format!("ADVANCED_FACE('',(#{b}),#{plane},.T.)")));
    }
    let list: Vec<String> = faces.iter().map(|f| format!("#{f}")).collect();
    let shell = w.add(format!("CLOSED_SHELL('',({}))", list.join(",")));
    w.add(format!("MANIFOLD_SOLID_BREP('',#{shell})"));
    file(&w.lines)
}

/// A face that goes round its closed surface: its patch is the full revolution, and the seam
/// edge's two uses lie a period apart in parameter space, so the loop closes there. Without
/// the seam edge the face is refused naming it (it was read as a face of no area before).
#[test]
fn a_full_cylinder_with_a_seam_edge_is_exact() {
    let (r, h) = (2.0, 3.0);
    for seam_deg in [0.0, 75.0, 200.0] {
        let m = read(&seam_cylinder_file(r, h, seam_deg, true)).unwrap_or_else(|e| panic!("{seam_deg}°: {e}")).model;
        assert_eq!(m.faces.len(), 3);
        let side = face_area(&m.faces[0]);
        assert!(rel(side, 2.0 * PI * r * h) < 1e-12, "{seam_deg}°: side {side}");
        assert!(m.shells.len() == 1 && m.shells[0].closed, "{seam_deg}°: {:?} {:?}", m.notes, m.open_edges());
        assert!(rel(m.shells[0].volume, PI * r * r * h) < 1e-12, "{seam_deg}°: volume {}", m.shells[0].volume);
    }
    let e = error_of(&seam_cylinder_file(r, h, 30.0, false));
    assert!(e.message.contains("seam") && e.message.contains("ADVANCED_FACE"), "{e}");
}

/// A cone of base radius 1 at z = 0 and semi-angle 45° (apex at z = −1) as exporters write it:
/// the side bounded by the base circle and a seam edge from the base to the apex, used both
/// ways (the loop runs along the apex between them); a flat cap.
fn apex_cone_file() -> String {
    let mut w = Writer::default();
    let (b, a) = (w.point([1.0, 0.0, 0.0]), w.point([0.0, 0.0, -1.0]));
    let (vb, va) = (w.add(format!("VERTEX_POINT('',#{b})")), w.add(format!("VERTEX_POINT('',#{a})")));
    let pl = w.placement([0.0; 3], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
    let c = w.add(format!("CIRCLE('',#{pl},1.0)"));
    let circle = w.add(format!("EDGE_CURVE('',#{vb},#{vb},#{c},.T.)"));
    let p = w.point([1.0, 0.0, 0.0]);
    let d = w.direction([-std::f64::consts::FRAC_1_SQRT_2, 0.0, -std::f64::consts::FRAC_1_SQRT_2]);
    let v = w.add(format!("VECTOR('',#{d},1.)"));
    let line = w.add(format!("LINE('',#{p},#{v})"));
    let seam = w.add(format!("EDGE_CURVE('',#{vb},#{va},#{line},.T.)"));
    let oe = |w: &mut Writer, e: usize, f: bool| {
        w.add(format!("ORIENTED_EDGE('',*,*,#{e},{})", if f { ".T." } else { ".F." }))
    };
    let edges = [oe(&mut w, circle, false), oe(&mut w, seam, true), oe(&mut w, seam, false)];
    let lp = w.add(format!("EDGE_LOOP('',(#{},#{},#{}))", edges[0], edges[1], edges[2]));
    let bound = w.add(format!("FACE_OUTER_BOUND('',#{lp},.T.)"));
    let cone = w.add(format!("CONICAL_SURFACE('',#{pl},1.0,{:?})", std::f64::consts::FRAC_PI_4));
    let side = w.add(format!("ADVANCED_FACE('',(#{bound}),#{cone},.T.)"));
    let e = oe(&mut w, circle, true);
    let lp = w.add(format!("EDGE_LOOP('',(#{e}))"));
    let bound = w.add(format!("FACE_OUTER_BOUND('',#{lp},.T.)"));
    let cap_pl = w.placement([0.0; 3], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
    let plane = w.add(format!("PLANE('',#{cap_pl})"));
    let cap = w.add(format!("ADVANCED_FACE('',(#{bound}),#{plane},.T.)"));
    let shell = w.add(format!("CLOSED_SHELL('',(#{side},#{cap}))"));
    w.add(format!("MANIFOLD_SOLID_BREP('',#{shell})"));
    file(&w.lines)
}

/// The seam loop runs along the apex, where the angle is free: its second use of the seam is
/// where the loop began, and the cone is exact (side π√2, volume π/3).
#[test]
fn a_cone_closed_through_its_apex_is_exact() {
    let m = read(&apex_cone_file()).unwrap_or_else(|e| panic!("{e}")).model;
    let side = face_area(&m.faces[0]);
    assert!(rel(side, PI * 2f64.sqrt()) < 1e-10, "side {side}");
    assert!(m.shells.len() == 1 && m.shells[0].closed, "{:?} {:?}", m.notes, m.open_edges());
    assert!(rel(m.shells[0].volume, PI / 3.0) < 1e-10, "volume {}", m.shells[0].volume);
}

/// A box of side 3 with a void of side 1 inside (BREP_WITH_VOIDS, the void an
/// ORIENTED_CLOSED_SHELL turned inside out): two closed shells, 27 and 1 enclosed.
#[test]
fn a_solid_with_a_void_reads_both_shells() {
    let mut w = Writer::default();
    let shells = [box_shell(&mut w, [0.0; 3], [3.0; 3]), box_shell(&mut w, [1.0; 3], [1.0; 3])];
    let void = w.add(format!("ORIENTED_CLOSED_SHELL('',*,#{},.F.)", shells[1]));
    w.add(format!("BREP_WITH_VOIDS('',#{},(#{void}))", shells[0]));
    let m = read(&file(&w.lines)).unwrap_or_else(|e| panic!("{e}")).model;
    assert_eq!((m.faces.len(), m.shells.len()), (12, 2));
    let mut volumes: Vec<f64> = m.shells.iter().map(|s| s.volume).collect();
    volumes.sort_by(f64::total_cmp);
    assert!(
        m.shells.iter().all(|s| s.closed) && rel(volumes[0], 1.0) < 1e-12 && rel(volumes[1], 27.0) < 1e-12,
        "{volumes:?}"
    );
}

#[test]
fn a_rational_patch_in_its_complex_form() {
    // A quarter of a cylinder of radius 1 and height 2 as a rational B-spline surface (the
    // complex instance exporters write), one face bounded by its four sides.
    let mut w = Writer::default();
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let grid = [[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let mut rows = Vec::new();
    for g in grid {
        let a = w.point([g[0], g[1], 0.0]);
        let b = w.point([g[0], g[1], 2.0]);
        rows.push(format!("(#{a},#{b})"));
    }
    let surf = w.add(format!(
        "(BOUNDED_SURFACE()B_SPLINE_SURFACE(2,1,({}),.UNSPECIFIED.,.F.,.F.,.F.)B_SPLINE_SURFACE_WITH_KNOTS((3,3),(2,2),(0.,1.),(0.,1.),.UNSPECIFIED.)GEOMETRIC_REPRESENTATION_ITEM()RATIONAL_B_SPLINE_SURFACE(((1.,1.),({s:?},{s:?}),(1.,1.)))REPRESENTATION_ITEM('')SURFACE())",
        rows.join(",")
    ));
    let pts = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 2.0], [1.0, 0.0, 2.0]];
    for p in pts {
        let pp = w.point(p);
        let v = w.add(format!("VERTEX_POINT('',#{pp})"));
        w.vertices.push(v);
    }
    let mut edges = Vec::new();
    for (k, z) in [(0usize, 0.0), (1, 2.0)] {
        let pl = w.placement([0.0, 0.0, z], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
        let c = w.add(format!("CIRCLE('',#{pl},1.)"));
        let (a, b) = if k == 0 { (w.vertices[0], w.vertices[1]) } else { (w.vertices[3], w.vertices[2]) };
        let e = w.add(format!("EDGE_CURVE('',#{a},#{b},#{c},.T.)"));
        edges.push((e, k == 0));
    }
    let bottom = w.add(format!("ORIENTED_EDGE('',*,*,#{},.T.)", edges[0].0));
    let up = w.line_edge(&pts, 1, 2);
    let top = w.add(format!("ORIENTED_EDGE('',*,*,#{},.F.)", edges[1].0));
    let down = w.line_edge(&pts, 3, 0);
    let lp = w.add(format!("EDGE_LOOP('',(#{bottom},{up},#{top},{down}))"));
    let b = w.add(format!("FACE_OUTER_BOUND('',#{lp},.T.)"));
    let f = w.add(format!("ADVANCED_FACE('',(#{b}),#{surf},.T.)"));
    w.add(format!("OPEN_SHELL('',(#{f}))"));
    let m = read(&file(&w.lines)).unwrap_or_else(|e| panic!("{e}")).model;
    assert_eq!(m.faces.len(), 1);
    let area = face_area(&m.faces[0]);
    assert!(rel(area, PI) < 1e-10, "{area} vs π (a quarter of 2π·1·2)");
}

/// The box of each shell's vertices (the bodies here are boxes: their corners).
fn shell_boxes(m: &geometry::Model) -> Vec<[f64; 6]> {
    m.shells
        .iter()
        .map(|s| {
            let mut b = [f64::INFINITY, f64::INFINITY, f64::INFINITY, -f64::INFINITY, -f64::INFINITY, -f64::INFINITY];
            for e in m.edges.iter().filter(|e| e.uses.iter().any(|u| s.faces.contains(&u.0))) {
                for v in e.vertices {
                    let p = m.vertices[v.index()].point;
                    for k in 0..3 {
                        b[k] = b[k].min(p[k]);
                        b[k + 3] = b[k + 3].max(p[k]);
                    }
                }
            }
            b
        })
        .collect()
}

fn close(a: &[f64; 6], b: &[f64; 6], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

/// cad/nested-assembly.stp (written by cad/assembly.py): a part placed twice in a sub-assembly
/// (the relationships in both orders exporters write), the sub-assembly placed in the root, and
/// a solid mapped in by a MAPPED_ITEM. Each body where the script's docstring puts it by hand,
/// and where Open CASCADE puts it; faces tagged by product (or solid) name.
#[test]
fn an_assembly_places_every_instance_of_its_parts() {
    let m = read_file(&testdata::cad("nested-assembly.stp")).unwrap_or_else(|e| panic!("{e}")).model;
    assert_eq!((m.faces.len(), m.shells.len()), (18, 3));
    let by_hand =
        [[5.0, 0.0, 10.0, 6.0, 2.0, 13.0], [-2.0, 3.0, 10.0, 0.0, 4.0, 13.0], [-3.0, -7.0, 0.0, -2.5, -3.0, 0.5]];
    let occ = testdata::reference("nested-assembly.stp");
    let boxes = shell_boxes(&m);
    for (k, b) in boxes.iter().enumerate() {
        assert!(close(b, &by_hand[k], 1e-12), "body {k}: {b:?} against {:?}", by_hand[k]);
        assert!(close(b, &occ.solid_boxes[k], 1e-6), "body {k}: {b:?} against OCC's {:?}", occ.solid_boxes[k]);
        assert!(m.shells[k].closed && rel(m.shells[k].volume, occ.solid_volumes[k]) < 1e-12);
    }
    let names: Vec<&str> = m.tags.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["pod", "fin"]);
    assert!(m.faces[..12].iter().all(|f| f.tag == 0) && m.faces[12..].iter().all(|f| f.tag == 1));
}

/// A part wrapped in an assembly by an identity placement is read as the part (faces by number);
/// a placement cycle and a placement operator sourcegrid does not read are refused naming the
/// instance.
#[test]
fn an_assembly_cycle_or_an_unread_placement_is_refused() {
    let text = std::fs::read_to_string(testdata::cad("nested-assembly.stp")).unwrap();
    // One relationship more: the root placed inside the pod (whose space is already inside it).
    let id_of = |needle: &str| -> u64 {
        let line = text.lines().find(|l| l.contains(needle)).unwrap_or_else(|| panic!("{needle}"));
        line[1..line.find('=').unwrap()].parse().unwrap()
    };
    let pod_rep = id_of("=SHAPE_REPRESENTATION('',(#");
    let root_rep = text
        .lines()
        .rfind(|l| l.contains("=SHAPE_REPRESENTATION('',(#"))
        .map(|l| l[1..l.find('=').unwrap()].parse::<u64>().unwrap())
        .unwrap();
    let origin = id_of("AXIS2_PLACEMENT_3D(");
    let cycle = text.replacen(
        "ENDSEC;\nEND-ISO",
        &format!(
            "#9000=ITEM_DEFINED_TRANSFORMATION('','',#{origin},#{origin});\n#9001=(REPRESENTATION_RELATIONSHIP('','',#{root_rep},#{pod_rep})REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION(#9000)SHAPE_REPRESENTATION_RELATIONSHIP());\nENDSEC;\nEND-ISO"
        ),
        1,
    );
    let e = error_of(&cycle);
    assert!(e.message.contains("cycle") && e.id.is_some(), "{e}");
    // The first placement written as a Cartesian operator.
    let idt = id_of("ITEM_DEFINED_TRANSFORMATION");
    let line = text.lines().find(|l| l.starts_with(&format!("#{idt}="))).unwrap();
    let operator = text.replace(line, &format!("#{idt}=CARTESIAN_TRANSFORMATION_OPERATOR_3D('',$,$,#{origin},1.,$);"));
    let e = error_of(&operator);
    assert!(e.id == Some(idt) && e.message.contains("ITEM_DEFINED_TRANSFORMATION"), "{e}");
    // A box wrapped as a part of an assembly at the same placement: one body, faces by number.
    let good = box_file([1.0, 1.0, 1.0]);
    let wrapped = good.replacen(
        "ENDSEC;\nEND-ISO",
        "#900=CARTESIAN_POINT('',(0.,0.,0.));\n#901=AXIS2_PLACEMENT_3D('',#900,$,$);\n#902=SHAPE_REPRESENTATION('',(#901),#4);\n#903=ADVANCED_BREP_SHAPE_REPRESENTATION('',(#901,#BREP),#4);\n#904=ITEM_DEFINED_TRANSFORMATION('','',#901,#901);\n#905=(REPRESENTATION_RELATIONSHIP('','',#903,#902)REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION(#904)SHAPE_REPRESENTATION_RELATIONSHIP());\nENDSEC;\nEND-ISO",
        1,
    );
    let brep = good.lines().find(|l| l.contains("MANIFOLD_SOLID_BREP")).unwrap();
    let wrapped = wrapped.replace("#BREP", &brep[..brep.find('=').unwrap()]);
    let m = read(&wrapped).unwrap_or_else(|e| panic!("{e}")).model;
    assert_eq!((m.shells.len(), m.tags[0].name.as_str()), (1, "face1"));
    assert!(rel(m.shells[0].volume, 1.0) < 1e-12);
}

/// The box [0, 1] × [0, 2] × [0, 3] written in the part's unit, placed with its origin at
/// x = 100 of the assembly's unit; `inch_part` says which of the two is in inches (the other in
/// millimetres, the box file's own context #4).
fn mixed_units_file(inch_part: bool) -> String {
    let good = box_file([1.0, 2.0, 3.0]);
    let brep = good.lines().find(|l| l.contains("MANIFOLD_SOLID_BREP")).unwrap();
    let brep = &brep[..brep.find('=').unwrap()];
    let (part, assembly) = if inch_part { ("#903", "#4") } else { ("#4", "#903") };
    let extra = format!(
        "#900=(LENGTH_UNIT()NAMED_UNIT(*)CONVERSION_BASED_UNIT('INCH',#901));\n\
         #901=LENGTH_MEASURE_WITH_UNIT(LENGTH_MEASURE(25.4),#1);\n\
         #902=UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-06),#900,'distance_accuracy_value','');\n\
         #903=(GEOMETRIC_REPRESENTATION_CONTEXT(3)GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT((#902))GLOBAL_UNIT_ASSIGNED_CONTEXT((#900,#2))REPRESENTATION_CONTEXT('',''));\n\
         #904=CARTESIAN_POINT('',(0.,0.,0.));\n#905=AXIS2_PLACEMENT_3D('',#904,$,$);\n\
         #906=ADVANCED_BREP_SHAPE_REPRESENTATION('part',(#905,{brep}),{part});\n\
         #907=CARTESIAN_POINT('',(100.,0.,0.));\n#908=AXIS2_PLACEMENT_3D('',#907,$,$);\n\
         #909=SHAPE_REPRESENTATION('assembly',(#908),{assembly});\n\
         #910=ITEM_DEFINED_TRANSFORMATION('','',#905,#908);\n\
         #911=(REPRESENTATION_RELATIONSHIP('','',#906,#909)REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION(#910)SHAPE_REPRESENTATION_RELATIONSHIP());\n\
         ENDSEC;\nEND-ISO"
    );
    good.replacen("ENDSEC;\nEND-ISO", &extra, 1)
}

/// An inch part in a millimetre assembly is read in millimetres, and a millimetre part in an
/// inch assembly in inches: the model is in its root's unit, each part scaled into it.
#[test]
fn a_part_in_other_units_is_scaled_into_its_assemblys() {
    for (inch_part, units, k) in [(true, "MM", 25.4), (false, "INCH", 1.0 / 25.4)] {
        let m = read(&mixed_units_file(inch_part)).unwrap_or_else(|e| panic!("{e}")).model;
        assert_eq!(m.units, units);
        let b = shell_boxes(&m)[0];
        let want = [100.0, 0.0, 0.0, 100.0 + k, 2.0 * k, 3.0 * k];
        assert!(close(&b, &want, 1e-9 * (100.0 + k)), "{units}: {b:?} against {want:?}");
        assert!(m.shells[0].closed && rel(m.shells[0].volume, 6.0 * k * k * k) < 1e-12, "{}", m.shells[0].volume);
    }
}

#[track_caller]
fn error_of(text: &str) -> geometry::step::StepError {
    match read(text) {
        Ok(_) => panic!("accepted"),
        Err(e) => e,
    }
}

#[test]
fn broken_files_are_refused_naming_the_line_and_the_instance() {
    let good = box_file([1.0, 1.0, 1.0]);
    let line_of = |needle: &str| good.lines().position(|l| l.starts_with(needle)).unwrap() + 1;
    // A dangling reference: the first vertex's point removed.
    let first_point = good.lines().find(|l| l.contains("CARTESIAN_POINT")).unwrap().to_string();
    let id = first_point.split('=').next().unwrap().to_string();
    let text = good.replace(&format!("{first_point}\n"), "");
    let e = error_of(&text);
    assert!(e.message.contains(&format!("refers to {id}")) && e.line > 0 && e.id.is_some(), "{e}");
    // A parameter of the wrong type.
    let vector = good.lines().find(|l| l.contains("VECTOR(")).unwrap().to_string();
    let e = error_of(&good.replace(&vector, &vector.replace(",1.0)", ",'one')")));
    assert!(
        e.message.contains("magnitude must be a number") && e.line == line_of(vector.split('=').next().unwrap()),
        "{e}"
    );
    // Too few parameters.
    let e = error_of(&good.replace("PLANE('',", "PLANE("));
    assert!(e.message.contains("must be a reference") || e.message.contains("parameters"), "{e}");
    // An entity sourcegrid does not read, named with its face.
    let plane = good.lines().find(|l| l.contains("PLANE(")).unwrap().to_string();
    let pid = plane.split('=').next().unwrap();
    let e = error_of(&good.replace(&plane, &format!("{pid}=OFFSET_SURFACE('',#4,0.1,.F.);")));
    assert!(e.message.contains("OFFSET_SURFACE") && e.message.contains("of face #"), "{e}");
    // A reference cycle.
    let text = file(&[
        "#10=TRIMMED_CURVE('',#10,(),(),.T.,.UNSPECIFIED.);".into(),
        "#11=CARTESIAN_POINT('',(0.,0.,0.));".into(),
        "#12=VERTEX_POINT('',#11);".into(),
        "#13=CARTESIAN_POINT('',(1.,0.,0.));".into(),
        "#14=VERTEX_POINT('',#13);".into(),
        "#15=EDGE_CURVE('',#12,#14,#10,.T.);".into(),
        "#16=ORIENTED_EDGE('',*,*,#15,.T.);".into(),
        "#17=EDGE_LOOP('',(#16));".into(),
        "#18=FACE_BOUND('',#17,.T.);".into(),
        "#19=ADVANCED_FACE('',(#18),#4,.T.);".into(),
    ]);
    let e = error_of(&text);
    assert!(e.message.contains("too deep") || e.message.contains("cycle"), "{e}");
    // A knot count of 10¹² is refused before anything is allocated.
    let text = file(&[
        "#10=CARTESIAN_POINT('',(0.,0.,0.));".into(),
        "#11=CARTESIAN_POINT('',(1.,0.,0.));".into(),
        "#12=B_SPLINE_CURVE_WITH_KNOTS('',1,(#10,#11),.UNSPECIFIED.,.F.,.F.,(2,1000000000000),(0.,1.),.UNSPECIFIED.);"
            .into(),
        "#13=VERTEX_POINT('',#10);".into(),
        "#14=VERTEX_POINT('',#11);".into(),
        "#15=EDGE_CURVE('',#13,#14,#12,.T.);".into(),
        "#16=ORIENTED_EDGE('',*,*,#15,.T.);".into(),
        "#17=EDGE_LOOP('',(#16));".into(),
        "#18=FACE_BOUND('',#17,.T.);".into(),
        "#19=PLANE('',#20);".into(),
        "#20=AXIS2_PLACEMENT_3D('',#10,$,$);".into(),
        "#21=ADVANCED_FACE('',(#18),#19,.T.);".into(),
    ]);
    let e = error_of(&text);
    assert!(e.message.contains("multiplicities sum") && e.id == Some(12), "{e}");
    // Truncated anywhere: refused, never a panic.
    for cut in (0..good.len()).step_by(97) {
        assert!(read(&good[..cut]).is_err(), "cut at {cut}");
    }
    // Garbled bytes: never a panic.
    let mut bytes = good.clone().into_bytes();
    let mut x = 0x2545F4914F6CDD1Du64;
    for _ in 0..300 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let k = (x as usize) % bytes.len();
        bytes[k] = b"#(),;'=.$*0123456789E-"[(x >> 40) as usize % 22];
        let _ = read(&String::from_utf8_lossy(&bytes));
    }
}

#[test]
fn a_fuzzed_file_with_a_point_at_1e308_is_refused() {
    // The public filleted cube with one vertex moved to z = 1e308 (a fuzz finding: its patches'
    // sample distances overflowed and the projection indexed past its samples).
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz-cube-filet-far-point.stp");
    let e = read_file(&path).map(|_| ()).unwrap_err();
    assert!(e.message.contains("coordinate beyond") && e.id == Some(36), "{e}");
}

#[test]
fn one_thread_and_two_read_the_same_model() {
    let read_on = |threads: usize, name: &str| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| read_file(&testdata::cad(name)).unwrap().model)
    };
    for name in ["cube_filet.stp", "hemisph-cyl.stp"] {
        let (a, b) = (read_on(1, name), read_on(2, name));
        let bits = |m: &geometry::Model| m.faces.iter().map(|f| face_area(f).to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "{name}");
        assert_eq!(a.edges.len(), b.edges.len(), "{name}");
        assert_eq!(a.shells[0].volume.to_bits(), b.shells[0].volume.to_bits(), "{name}");
    }
}
