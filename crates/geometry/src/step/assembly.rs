//! Assemblies: where the file puts each body, and what it calls it.
//!
//! A body is a MANIFOLD_SOLID_BREP, FACETED_BREP, BREP_WITH_VOIDS or SHELL_BASED_SURFACE_MODEL,
//! an item of a representation (ADVANCED_BREP_SHAPE_REPRESENTATION, SHAPE_REPRESENTATION, …).
//! Representations are placed in one another two ways, both read here:
//!
//! - a REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION (AP203/AP214's assembly structure, with
//!   the NEXT_ASSEMBLY_USAGE_OCCURRENCE of its CONTEXT_DEPENDENT_SHAPE_REPRESENTATION telling the
//!   component from the assembly) whose ITEM_DEFINED_TRANSFORMATION maps rep_1's coordinates to
//!   rep_2's: x₂ = F(item₂) F(item₁)⁻¹ x₁, F(a) the placement's frame as a matrix;
//! - a MAPPED_ITEM, whose representation map's origin is carried onto its target.
//!
//! A relationship without a transformation (SHAPE_REPRESENTATION_RELATIONSHIP) joins two
//! representations of one space. Each representation's lengths are in its own context's unit: a
//! placement between spaces of two units scales by their ratio, x₂ = F(item₂) S(k₁/k₂)
//! F(item₁)⁻¹ x₁ with kᵢ the metres per unit of space i, and every body is brought into the
//! unit of the model — the first body's root space's — so an inch part in a millimetre
//! assembly is read in millimetres. A space that no relationship places is a root, at the file's
//! own coordinates; every path from a root down to a body is one instance of it, so a part used
//! twice is two bodies. Each body's name is that of the PRODUCT of a
//! SHAPE_DEFINITION_REPRESENTATION on its space, else the solid's own. This is what OpenCASCADE's STEP reader does with the same files (the tests
//! compare placed bodies with it).

use std::collections::HashMap;

use nalgebra::Matrix4;

use super::part21::{Instance, Value};
use super::{Reader, StepError};

/// Bodies an assembly may expand to (nested instancing multiplies).
pub const MAX_BODIES: usize = 10_000;

/// The bodies of a file, and the context whose units the model is in.
#[derive(Clone, Debug, Default)]
pub struct Assembly {
    /// Every placed body.
    pub bodies: Vec<Body>,
    /// The model's context: that of the first body's root space (none when no representation
    /// holds a body).
    pub context: Option<u64>,
    /// The smallest distance uncertainty of the bodies' contexts, in the model's unit.
    pub uncertainty: Option<f64>,
}

/// One placed body: its shells, where it is, and its product's name.
#[derive(Clone, Debug)]
pub struct Body {
    /// The shells (CLOSED_SHELL / OPEN_SHELL ids), outer shell first.
    pub shells: Vec<u64>,
    /// From the body's coordinates to the model's, in the model's unit (none: where and as it
    /// is defined).
    pub placement: Option<Matrix4<f64>>,
    /// Its PRODUCT's name, else the solid's own (when the file gives one).
    pub name: Option<String>,
}

/// Every body of the file with its placements, in file order (then instance order), in the
/// unit of the first body's root space. Shells that no body item holds are one body each, where
/// they are defined.
pub fn bodies(r: &Reader) -> Result<Assembly, StepError> {
    let ex = r.exchange();
    let graph = Graph::new(r)?;
    let mut placed: Vec<(Body, Option<usize>, Option<usize>)> = Vec::new();
    let mut held = std::collections::BTreeSet::new();
    for inst in &ex.instances {
        let Some(shells) = body_shells(r, inst)? else { continue };
        held.extend(shells.iter().copied());
        let own = match inst.records[0].params.first() {
            Some(Value::Str(s)) if !s.trim().is_empty() => Some(s.trim().to_string()),
            _ => None,
        };
        let spaces: Vec<usize> = graph.holders.get(&inst.id).cloned().unwrap_or_default();
        if spaces.is_empty() {
            placed.push((Body { shells, placement: None, name: own }, None, None));
            continue;
        }
        for s in spaces {
            let name = graph.product.get(&s).cloned().or_else(|| own.clone());
            for (placement, root) in graph.placements(r, s)? {
                placed.push((Body { shells: shells.clone(), placement, name: name.clone() }, Some(root), Some(s)));
                if placed.len() > MAX_BODIES {
                    return Err(r.fail(inst, format!("the assembly places more than {MAX_BODIES} bodies")));
                }
            }
        }
    }
    for inst in &ex.instances {
        if (inst.record("CLOSED_SHELL").is_some() || inst.record("OPEN_SHELL").is_some()) && !held.contains(&inst.id) {
            placed.push((Body { shells: vec![inst.id], placement: None, name: None }, None, None));
        }
    }
    // The model's unit: the first body's root space's; every other root scaled into it.
    let model = placed.iter().find_map(|(_, root, _)| *root);
    let context = model.and_then(|m| graph.context.get(&m).copied());
    let k_model = model.and_then(|m| graph.metres.get(&m).copied());
    let mut uncertainty: Option<f64> = None;
    let mut bodies = Vec::with_capacity(placed.len());
    for (mut body, root, space) in placed {
        let ratio = |s: Option<usize>| match (s.and_then(|s| graph.metres.get(&s)), k_model) {
            (Some(k), Some(m)) => k / m,
            _ => 1.0,
        };
        if let Some(u) = space.and_then(|s| graph.uncertainty.get(&s)) {
            let u = u * ratio(space);
            uncertainty = Some(uncertainty.map_or(u, |x| x.min(u)));
        }
        let k = ratio(root);
        if k != 1.0 {
            let m = scaling(k) * body.placement.unwrap_or_else(Matrix4::identity);
            body.placement = Some(m);
        }
        bodies.push(body);
    }
    Ok(Assembly { bodies, context, uncertainty })
}

/// The uniform scaling by `k`.
fn scaling(k: f64) -> Matrix4<f64> {
    Matrix4::new_nonuniform_scaling(&nalgebra::Vector3::repeat(k))
}

/// The shells of a body item (CLOSED_SHELL / OPEN_SHELL ids, an ORIENTED_… shell taken as the
/// shell it orients: sewing orients every shell itself), or `None` when `inst` is not one.
fn body_shells(r: &Reader, inst: &Instance) -> Result<Option<Vec<u64>>, StepError> {
    let shell = |id: u64| -> Result<u64, StepError> {
        let s = r.get(id)?;
        match s.record("ORIENTED_CLOSED_SHELL").or_else(|| s.record("ORIENTED_OPEN_SHELL")) {
            Some(rec) => r.reference(s, r.param(s, rec, 2)?, "shell element"),
            None => Ok(id),
        }
    };
    let ids = if let Some(rec) = inst.record("MANIFOLD_SOLID_BREP").or_else(|| inst.record("FACETED_BREP")) {
        vec![r.reference(inst, r.param(inst, rec, 1)?, "outer")?]
    } else if let Some(rec) = inst.record("BREP_WITH_VOIDS") {
        let mut s = vec![r.reference(inst, r.param(inst, rec, 1)?, "outer")?];
        s.extend(r.references(inst, r.param(inst, rec, 2)?, "voids")?);
        s
    } else if let Some(rec) = inst.record("SHELL_BASED_SURFACE_MODEL") {
        r.references(inst, r.param(inst, rec, 1)?, "sbsm_boundary")?
    } else {
        return Ok(None);
    };
    ids.into_iter().map(shell).collect::<Result<Vec<_>, _>>().map(Some)
}

/// A representation's record (`…REPRESENTATION` with an item list), if `inst` is one.
fn representation_items(inst: &Instance) -> Option<&[Value]> {
    inst.records.iter().find_map(|rec| match rec.params.get(1) {
        Some(Value::List(items)) if rec.name == "REPRESENTATION" || rec.name.ends_with("_REPRESENTATION") => {
            Some(items.as_slice())
        }
        _ => None,
    })
}

/// A placement in a root space's coordinates (none: the identity), with that root.
type Placed = (Option<Matrix4<f64>>, usize);

/// A placement of one space in another: x_parent = transform · x_child.
struct Link {
    parent: usize,
    transform: Matrix4<f64>,
    /// The instance that places it (for messages).
    by: u64,
}

/// Representations grouped into spaces (those joined without a transformation share one), the
/// links placing spaces in others, and each space's product.
struct Graph {
    /// Representation id → space.
    space: HashMap<u64, usize>,
    /// Body item id → the spaces whose representations list it.
    holders: HashMap<u64, Vec<usize>>,
    /// Space → links to the spaces it is placed in.
    parents: HashMap<usize, Vec<Link>>,
    /// Space → its product's name.
    product: HashMap<usize, String>,
    /// Space → its representations' context (the first one's).
    context: HashMap<usize, u64>,
    /// Space → metres per length unit of its context, where the context says.
    metres: HashMap<usize, f64>,
    /// Space → its context's distance uncertainty, in the context's unit.
    uncertainty: HashMap<usize, f64>,
}

impl Graph {
    fn new(r: &Reader) -> Result<Graph, StepError> {
        let ex = r.exchange();
        let reps: Vec<&Instance> = ex.instances.iter().filter(|i| representation_items(i).is_some()).collect();
        // Spaces: union-find over representations joined without a transformation.
        let index: HashMap<u64, usize> = reps.iter().enumerate().map(|(k, i)| (i.id, k)).collect();
        let mut uf: Vec<usize> = (0..reps.len()).collect();
        fn root(uf: &mut [usize], mut k: usize) -> usize {
            while uf[k] != k {
                uf[k] = uf[uf[k]];
                k = uf[k];
            }
            k
        }
        let mut transformed = Vec::new();
        for inst in &ex.instances {
            // REPRESENTATION_RELATIONSHIP in a complex instance, or a subtype (SHAPE_…) alone.
            let Some(rel) =
                inst.records.iter().find(|x| x.name.ends_with("REPRESENTATION_RELATIONSHIP") && x.params.len() >= 4)
            else {
                continue;
            };
            let (a, b) = (
                r.reference(inst, r.param(inst, rel, 2)?, "rep_1")?,
                r.reference(inst, r.param(inst, rel, 3)?, "rep_2")?,
            );
            let (Some(&ka), Some(&kb)) = (index.get(&a), index.get(&b)) else {
                return Err(r.fail(inst, "rep_1 and rep_2 must be representations"));
            };
            match inst.record("REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION") {
                Some(t) => transformed.push((inst, ka, kb, r.reference(inst, r.param(inst, t, 0)?, "transformation")?)),
                None => {
                    let (ra, rb) = (root(&mut uf, ka), root(&mut uf, kb));
                    uf[ra] = rb;
                }
            }
        }
        let space: HashMap<u64, usize> = reps.iter().enumerate().map(|(k, i)| (i.id, root(&mut uf, k))).collect();
        let mut g = Graph {
            space,
            holders: HashMap::new(),
            parents: HashMap::new(),
            product: HashMap::new(),
            context: HashMap::new(),
            metres: HashMap::new(),
            uncertainty: HashMap::new(),
        };
        for rep in &reps {
            let s = g.space[&rep.id];
            let Some(id) = representation_context(rep) else { continue };
            if g.context.contains_key(&s) || r.exchange().get(id).is_none() {
                continue;
            }
            let c = r.context_of(id)?;
            g.context.insert(s, id);
            if let Some(m) = c.metres {
                g.metres.insert(s, m);
            }
            if let Some(u) = c.uncertainty {
                g.uncertainty.insert(s, u);
            }
        }
        let definitions = g.products(r);
        let components = components(r);
        for &(inst, ka, kb, t) in &transformed {
            let (sa, sb) = (g.space[&reps[ka].id], g.space[&reps[kb].id]);
            let (a, b) = r.transformation(t)?;
            // rep_1 → rep_2 maps the component into the assembly, unless the occurrence says
            // rep_2 is the component (exporters write both orders).
            let component = components.get(&inst.id).and_then(|pd| definitions.get(pd)).copied();
            let link = if component == Some(sb) && component != Some(sa) {
                (sb, Link { parent: sa, transform: g.carry(r, (b, sb), (a, sa))?, by: inst.id })
            } else {
                (sa, Link { parent: sb, transform: g.carry(r, (a, sa), (b, sb))?, by: inst.id })
            };
            g.parents.entry(link.0).or_default().push(link.1);
        }
        for rep in &reps {
            let s = g.space[&rep.id];
            for item in representation_items(rep).unwrap_or_default() {
                let Value::Ref(id) = item else { continue };
                let Some(it) = ex.get(*id) else { continue };
                if body_shells(r, it)?.is_some() {
                    let h = g.holders.entry(*id).or_default();
                    if !h.contains(&s) {
                        h.push(s);
                    }
                } else if let Some(m) = it.record("MAPPED_ITEM") {
                    let map = r.get(r.reference(it, r.param(it, m, 1)?, "mapping_source")?)?;
                    let rm = r.record(map, "REPRESENTATION_MAP")?;
                    let origin = r.reference(map, r.param(map, rm, 0)?, "mapping_origin")?;
                    let mapped = r.reference(map, r.param(map, rm, 1)?, "mapped_representation")?;
                    let target = r.reference(it, r.param(it, m, 2)?, "mapping_target")?;
                    let Some(&child) = g.space.get(&mapped) else {
                        return Err(r.fail(map, "mapped_representation must be a representation"));
                    };
                    let transform = g.carry(r, (origin, child), (target, s))?;
                    g.parents.entry(child).or_default().push(Link { parent: s, transform, by: it.id });
                }
            }
        }
        Ok(g)
    }

    /// Each space's product name (from SHAPE_DEFINITION_REPRESENTATION → PRODUCT_DEFINITION_SHAPE
    /// → PRODUCT_DEFINITION → …FORMATION → PRODUCT), and the space of each product definition.
    fn products(&mut self, r: &Reader) -> HashMap<u64, usize> {
        let mut definitions = HashMap::new();
        for inst in &r.exchange().instances {
            let Some(sdr) = inst.record("SHAPE_DEFINITION_REPRESENTATION") else { continue };
            let (Some(Value::Ref(pds)), Some(Value::Ref(rep))) = (sdr.params.first(), sdr.params.get(1)) else {
                continue;
            };
            let Some(&s) = self.space.get(rep) else { continue };
            let Some(pd) = definition_of(r, *pds) else { continue };
            definitions.insert(pd, s);
            if let Some(name) = product_name(r, pd) {
                self.product.entry(s).or_insert(name);
            }
        }
        definitions
    }

    /// The map carrying space `from`'s coordinates into space `to`'s, which puts the placement
    /// `item_from` (in `from`) onto `item_to` (in `to`): F(item_to) S(k_from/k_to) F(item_from)⁻¹.
    fn carry(
        &self,
        r: &Reader,
        (item_from, from): (u64, usize),
        (item_to, to): (u64, usize),
    ) -> Result<Matrix4<f64>, StepError> {
        let k = match (self.metres.get(&from), self.metres.get(&to)) {
            (Some(a), Some(b)) => a / b,
            _ => 1.0,
        };
        Ok(frame_matrix(r, item_to)? * scaling(k) * inverse(&frame_matrix(r, item_from)?))
    }

    /// Every placement of space `s` in its root's coordinates (one per path to a root), with
    /// that root.
    fn placements(&self, r: &Reader, s: usize) -> Result<Vec<Placed>, StepError> {
        let mut out = Vec::new();
        self.walk(r, s, None, &mut Vec::new(), &mut out)?;
        Ok(out)
    }

    fn walk(
        &self,
        r: &Reader,
        s: usize,
        below: Option<Matrix4<f64>>,
        path: &mut Vec<usize>,
        out: &mut Vec<Placed>,
    ) -> Result<(), StepError> {
        let Some(links) = self.parents.get(&s).filter(|l| !l.is_empty()) else {
            out.push((below, s));
            return Ok(());
        };
        path.push(s);
        for l in links {
            if path.contains(&l.parent) {
                return Err(r.fail(r.get(l.by)?, "the assembly places a representation inside itself (a cycle)"));
            }
            let m = below.map_or(l.transform, |b| l.transform * b);
            self.walk(r, l.parent, Some(m), path, out)?;
            if out.len() > MAX_BODIES {
                return Err(r.fail(r.get(l.by)?, format!("the assembly places more than {MAX_BODIES} bodies")));
            }
        }
        path.pop();
        Ok(())
    }
}

/// A representation's context_of_items (its third parameter).
fn representation_context(inst: &Instance) -> Option<u64> {
    inst.records.iter().find_map(|rec| match (rec.params.get(1), rec.params.get(2)) {
        (Some(Value::List(_)), Some(Value::Ref(c)))
            if rec.name == "REPRESENTATION" || rec.name.ends_with("_REPRESENTATION") =>
        {
            Some(*c)
        }
        _ => None,
    })
}

/// Relationship id → the component's PRODUCT_DEFINITION, from each
/// CONTEXT_DEPENDENT_SHAPE_REPRESENTATION (relationship, PRODUCT_DEFINITION_SHAPE of a
/// NEXT_ASSEMBLY_USAGE_OCCURRENCE, whose related_product_definition is the component).
fn components(r: &Reader) -> HashMap<u64, u64> {
    let mut out = HashMap::new();
    for inst in &r.exchange().instances {
        let Some(cdsr) = inst.record("CONTEXT_DEPENDENT_SHAPE_REPRESENTATION") else { continue };
        let (Some(Value::Ref(rel)), Some(Value::Ref(pds))) = (cdsr.params.first(), cdsr.params.get(1)) else {
            continue;
        };
        let Some(occurrence) = definition_of(r, *pds).and_then(|o| r.exchange().get(o)) else { continue };
        let Some(Value::Ref(child)) =
            occurrence.records.iter().find(|x| x.params.len() >= 5).and_then(|x| x.params.get(4))
        else {
            continue;
        };
        out.insert(*rel, *child);
    }
    out
}

/// The definition a PRODUCT_DEFINITION_SHAPE (or PROPERTY_DEFINITION) is of.
fn definition_of(r: &Reader, pds: u64) -> Option<u64> {
    let inst = r.exchange().get(pds)?;
    let rec = inst.record("PRODUCT_DEFINITION_SHAPE").or_else(|| inst.record("PROPERTY_DEFINITION"))?;
    match rec.params.get(2) {
        Some(Value::Ref(d)) => Some(*d),
        _ => None,
    }
}

/// PRODUCT_DEFINITION → formation → PRODUCT: its name (or its id when the name is empty).
fn product_name(r: &Reader, pd: u64) -> Option<String> {
    let ex = r.exchange();
    let d = ex.get(pd)?;
    let Some(Value::Ref(f)) = d.record("PRODUCT_DEFINITION")?.params.get(2) else { return None };
    let formation = ex.get(*f)?;
    let rec = formation.records.iter().find(|x| x.name.starts_with("PRODUCT_DEFINITION_FORMATION"))?;
    let Some(Value::Ref(p)) = rec.params.get(2) else { return None };
    let product = ex.get(*p)?.record("PRODUCT")?;
    let text = |k: usize| match product.params.get(k) {
        Some(Value::Str(s)) if !s.trim().is_empty() => Some(s.trim().to_string()),
        _ => None,
    };
    text(1).or_else(|| text(0))
}

/// A placement's frame as the matrix from its local coordinates to its representation's.
fn frame_matrix(r: &Reader, id: u64) -> Result<Matrix4<f64>, StepError> {
    let f = r.frame(id)?;
    Ok(Matrix4::new(
        f.x.x, f.y.x, f.z.x, f.o.x, f.x.y, f.y.y, f.z.y, f.o.y, f.x.z, f.y.z, f.z.z, f.o.z, 0.0, 0.0, 0.0, 1.0,
    ))
}

/// The inverse of a rigid motion [R t; 0 1]: [Rᵀ −Rᵀt; 0 1].
fn inverse(m: &Matrix4<f64>) -> Matrix4<f64> {
    let rt = m.fixed_view::<3, 3>(0, 0).transpose();
    let t = -(rt * m.fixed_view::<3, 1>(0, 3));
    let mut out = Matrix4::identity();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
    out.fixed_view_mut::<3, 1>(0, 3).copy_from(&t);
    out
}

impl Reader<'_> {
    /// A relationship's transformation operator: its two placements, the first in rep_1, the
    /// second in rep_2.
    fn transformation(&self, id: u64) -> Result<(u64, u64), StepError> {
        let inst = self.get(id)?;
        let Some(t) = inst.record("ITEM_DEFINED_TRANSFORMATION") else {
            return Err(self.fail(
                inst,
                "an assembly placement that sourcegrid does not read (ITEM_DEFINED_TRANSFORMATION between two AXIS2_PLACEMENT_3Ds is read)",
            ));
        };
        let a = self.reference(inst, self.param(inst, t, 2)?, "transform_item_1")?;
        let b = self.reference(inst, self.param(inst, t, 3)?, "transform_item_2")?;
        Ok((a, b))
    }
}

/// A product name as a tag: letters, digits, `_`, `-` and `.` kept, every other run of
/// characters one `_` (solver patch names are single words).
pub fn tag_name(product: &str) -> String {
    let mut out = String::new();
    for c in product.chars() {
        if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') {
            out.push(c);
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    let t = out.trim_matches('_').to_string();
    if t.is_empty() {
        "body".into()
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inverse_of_a_rigid_motion_undoes_it() {
        let m = Matrix4::new(0.0, -1.0, 0.0, 3.0, 1.0, 0.0, 0.0, -2.0, 0.0, 0.0, 1.0, 5.0, 0.0, 0.0, 0.0, 1.0);
        let p = nalgebra::Vector4::new(0.3, 0.7, -1.1, 1.0);
        let back = inverse(&m) * (m * p);
        assert!((back - p).norm() < 1e-15, "{back}");
    }

    #[test]
    fn product_names_become_single_words() {
        assert_eq!(tag_name("Open CASCADE STEP translator 6.8 1"), "Open_CASCADE_STEP_translator_6.8_1");
        assert_eq!(tag_name("  wing/left (v2) "), "wing_left_v2");
        assert_eq!(tag_name("***"), "body");
    }
}
