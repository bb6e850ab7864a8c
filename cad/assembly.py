#!/usr/bin/env python3
"""Writes nested-assembly.stp beside this script: a STEP AP214 assembly made for sourcegrid's tests
(it is not from elsewhere). Its parts are boxes, so every placed body's box is known by hand:

- product `pod`, the box [0, 1] x [0, 2] x [0, 3], used twice by the sub-assembly `nacelles`:
  once moved by (5, 0, 0); once turned 90 degrees about z and moved to (0, 3, 0), that
  relationship written with rep_1 the assembly (the other order, which exporters also write);
- `nacelles` placed in the root `aircraft` by (0, 0, 10): the pods end in
  [5, 6] x [0, 2] x [10, 13] and [-2, 0] x [3, 4] x [10, 13];
- the solid `fin` (of no product of its own), the box [0, 0.5] x [0, 0.5] x [0, 4], placed in `aircraft` by a MAPPED_ITEM
  whose target turns z into -y and sits at (-3, -3, 0): it ends in [-3, -2.5] x [-7, -3] x [0, 0.5].

usage: python3 cad/assembly.py
"""
import pathlib

lines = []


def add(text):
    lines.append(text)
    return 10 + len(lines) - 1


def point(p):
    return add("CARTESIAN_POINT('',(%r,%r,%r))" % tuple(float(x) for x in p))


def direction(d):
    return add("DIRECTION('',(%r,%r,%r))" % tuple(float(x) for x in d))


def placement(o, z=(0, 0, 1), x=(1, 0, 0)):
    return add("AXIS2_PLACEMENT_3D('',#%d,#%d,#%d)" % (point(o), direction(z), direction(x)))


def box(size, name=""):
    """A closed shell of six planes around [0, a] x [0, b] x [0, c]; returns its solid."""
    corners = [tuple(size[i] * ((k >> i) & 1) for i in range(3)) for k in range(8)]
    vertices = [add("VERTEX_POINT('',#%d)" % point(p)) for p in corners]
    edges = {}

    def edge(a, b):
        key = (min(a, b), max(a, b))
        if key not in edges:
            p, q = corners[key[0]], corners[key[1]]
            d = [q[i] - p[i] for i in range(3)]
            n = sum(x * x for x in d) ** 0.5
            v = add("VECTOR('',#%d,%r)" % (direction([x / n for x in d]), n))
            line = add("LINE('',#%d,#%d)" % (point(p), v))
            edges[key] = add("EDGE_CURVE('',#%d,#%d,#%d,.T.)" % (vertices[key[0]], vertices[key[1]], line))
        return add("ORIENTED_EDGE('',*,*,#%d,%s)" % (edges[key], ".T." if a < b else ".F."))

    # Each face's corners counter-clockwise seen from outside, and its outward normal.
    sides = [([0, 2, 3, 1], (0, 0, -1)), ([4, 5, 7, 6], (0, 0, 1)), ([0, 1, 5, 4], (0, -1, 0)),
             ([2, 6, 7, 3], (0, 1, 0)), ([0, 4, 6, 2], (-1, 0, 0)), ([1, 3, 7, 5], (1, 0, 0))]
    faces = []
    for c, n in sides:
        loop = add("EDGE_LOOP('',(%s))" % ",".join("#%d" % edge(c[k], c[(k + 1) % 4]) for k in range(4)))
        bound = add("FACE_OUTER_BOUND('',#%d,.T.)" % loop)
        plane = add("PLANE('',#%d)" % placement(corners[c[0]], n, (1, 0, 0) if n[0] == 0 else (0, 1, 0)))
        faces.append(add("ADVANCED_FACE('',(#%d),#%d,.T.)" % (bound, plane)))
    shell = add("CLOSED_SHELL('',(%s))" % ",".join("#%d" % f for f in faces))
    return add("MANIFOLD_SOLID_BREP('%s',#%d)" % (name, shell))


application = add("APPLICATION_CONTEXT('automotive design')")
product_context = add("PRODUCT_CONTEXT('',#%d,'mechanical')" % application)
definition_context = add("PRODUCT_DEFINITION_CONTEXT('part definition',#%d,'design')" % application)


def product(name, items):
    """A product whose shape representation holds `items` (ids); returns (definition, rep)."""
    p = add("PRODUCT('%s','%s','',(#%d))" % (name, name, product_context))
    formation = add("PRODUCT_DEFINITION_FORMATION('','',#%d)" % p)
    definition = add("PRODUCT_DEFINITION('design','',#%d,#%d)" % (formation, definition_context))
    rep = add("SHAPE_REPRESENTATION('',(%s),#4)" % ",".join("#%d" % i for i in items))
    shape = add("PRODUCT_DEFINITION_SHAPE('','',#%d)" % definition)
    add("SHAPE_DEFINITION_REPRESENTATION(#%d,#%d)" % (shape, rep))
    return definition, rep


def part(name, size):
    """A part: its solid in an ADVANCED_BREP_SHAPE_REPRESENTATION joined to the product's shape
    representation (one space, no transformation). Returns (definition, rep, origin)."""
    origin = placement((0, 0, 0))
    solid = box(size)
    definition, rep = product(name, [origin])
    brep_rep = add("ADVANCED_BREP_SHAPE_REPRESENTATION('',(#%d,#%d),#4)" % (solid, origin))
    add("SHAPE_REPRESENTATION_RELATIONSHIP('','',#%d,#%d)" % (rep, brep_rep))
    return definition, rep, origin


occurrences = [0]


def use(parent, child, at, child_first=True):
    """Places child (definition, rep, origin) in parent (definition, rep) at placement `at`
    (an id among the parent's items)."""
    occurrences[0] += 1
    nauo = add("NEXT_ASSEMBLY_USAGE_OCCURRENCE('NAUO%d','','',#%d,#%d,$)" % (occurrences[0], parent[0], child[0]))
    shape = add("PRODUCT_DEFINITION_SHAPE('','',#%d)" % nauo)
    if child_first:
        t = add("ITEM_DEFINED_TRANSFORMATION('','',#%d,#%d)" % (child[2], at))
        reps = (child[1], parent[1])
    else:
        t = add("ITEM_DEFINED_TRANSFORMATION('','',#%d,#%d)" % (at, child[2]))
        reps = (parent[1], child[1])
    rel = add("(REPRESENTATION_RELATIONSHIP('','',#%d,#%d)REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION(#%d)"
              "SHAPE_REPRESENTATION_RELATIONSHIP())" % (reps[0], reps[1], t))
    add("CONTEXT_DEPENDENT_SHAPE_REPRESENTATION(#%d,#%d)" % (rel, shape))


pod = part("pod", (1, 2, 3))
# The sub-assembly: its own origin and the two placements of the pod.
nacelles_origin = placement((0, 0, 0))
pod_1 = placement((5, 0, 0))
pod_2 = placement((0, 3, 0), (0, 0, 1), (0, 1, 0))
nacelles = product("nacelles", [nacelles_origin, pod_1, pod_2]) + (nacelles_origin,)
use(nacelles, pod, pod_1)
use(nacelles, pod, pod_2, child_first=False)
# The fin: a representation of no product of its own (its solid named), mapped into the root
# by a MAPPED_ITEM.
fin_origin = placement((0, 0, 0))
fin_solid = box((0.5, 0.5, 4), "fin")
fin_rep = add("ADVANCED_BREP_SHAPE_REPRESENTATION('fin',(#%d,#%d),#4)" % (fin_solid, fin_origin))
fin_map = add("REPRESENTATION_MAP(#%d,#%d)" % (fin_origin, fin_rep))
fin_target = placement((-3, -3, 0), (0, -1, 0), (1, 0, 0))
fin_item = add("MAPPED_ITEM('',#%d,#%d)" % (fin_map, fin_target))
# The root.
root_origin = placement((0, 0, 0))
nacelles_at = placement((0, 0, 10))
aircraft = product("aircraft", [root_origin, nacelles_at, fin_item]) + (root_origin,)
use(aircraft, nacelles, nacelles_at)

text = "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('sourcegrid test assembly'),'2;1');\n"
text += "FILE_NAME('nested-assembly.stp','2026-12-20T00:00:00',(''),(''),'cad/assembly.py','','');\n"
text += "FILE_SCHEMA(('AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }'));\nENDSEC;\nDATA;\n"
text += "#1=(LENGTH_UNIT()NAMED_UNIT(*)SI_UNIT(.MILLI.,.METRE.));\n"
text += "#2=(NAMED_UNIT(*)PLANE_ANGLE_UNIT()SI_UNIT($,.RADIAN.));\n"
text += "#3=UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-07),#1,'distance_accuracy_value','');\n"
text += ("#4=(GEOMETRIC_REPRESENTATION_CONTEXT(3)GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT((#3))"
         "GLOBAL_UNIT_ASSIGNED_CONTEXT((#1,#2))REPRESENTATION_CONTEXT('',''));\n")
text += "".join("#%d=%s;\n" % (10 + i, l) for i, l in enumerate(lines))
text += "ENDSEC;\nEND-ISO-10303-21;\n"
out = pathlib.Path(__file__).resolve().parent / "nested-assembly.stp"
out.write_text(text)
print(f"wrote {out}")
