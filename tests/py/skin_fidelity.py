"""Independent check of a coated robot's skin (soft_skin coat --mesh OUT.obj --json):

- every shell (one per coated link, or per group of parts of a link coated with several tubes:
  `pieces` in the JSON; split by the file's own vertex indices) is a closed,
  consistently wound 2-manifold of positive volume (trimesh);
- the two-sided distance between the skin and the URDF's collision geometry, placed by
  Pinocchio at the zero configuration, skin → geometry and geometry → skin, mean / p95 / max in
  mm, on area-uniform samples: per link (its skin against its own parts) and for the robot
  (the outer surface of the union of all skins against that of all parts).

A part is a primitive or one closed piece of a mesh (CAD meshes are often solids that pass
through each other). A sample of one part is on the outer surface unless another part holds it,
or holds it stepped 1 mm outward (a face two parts share). Same definitions as soft_skin's own
`fidelity_mm`, computed here with other code and other libraries. Prints one JSON object.

usage: skin_fidelity.py URDF SKIN.obj COAT.json [PACKAGE_DIR ...]
       skin_fidelity.py --closed-only DIR   (the shells' check alone, for every DIR/NAME.obj
                                             with its DIR/NAME.json: one JSON line each)
"""
import json
import sys

import numpy as np
import pinocchio as pin
import trimesh
from scipy.spatial import cKDTree

SAMPLES = 3000
NUDGE = 1e-3


class Part:
    """A primitive (exact containment in closed form) or a closed piece of a mesh."""

    def __init__(self, mesh, kind=None, dims=None):
        self.mesh, self.kind, self.dims = mesh, kind, dims
        self.inv = np.eye(4)

    def place(self, homogeneous):
        self.mesh.apply_transform(homogeneous)
        self.inv = np.linalg.inv(homogeneous)

    def holds(self, pts):
        if self.kind is None:
            if not self.mesh.is_watertight:
                return np.zeros(len(pts), dtype=bool)  # an open mesh holds nothing
            return self.mesh.contains(pts)
        q = pts @ self.inv[:3, :3].T + self.inv[:3, 3]
        if self.kind == "Box":
            return np.all(np.abs(q) < self.dims, axis=1)
        if self.kind == "Sphere":
            return np.linalg.norm(q, axis=1) < self.dims
        r, h = self.dims
        if self.kind == "Cylinder":
            return (np.hypot(q[:, 0], q[:, 1]) < r) & (np.abs(q[:, 2]) < h)
        z = np.clip(q[:, 2], -h, h)  # Capsule
        return np.linalg.norm(q - np.stack([0 * z, 0 * z, z], axis=1), axis=1) < r


def parts_of(go):
    g = go.geometry
    kind = type(g).__name__
    if kind == "Box":
        return [Part(trimesh.creation.box(extents=2.0 * np.asarray(g.halfSide)), kind, np.asarray(g.halfSide))]
    if kind == "Sphere":
        return [Part(trimesh.creation.icosphere(subdivisions=5, radius=g.radius), kind, g.radius)]
    if kind == "Cylinder":
        m = trimesh.creation.cylinder(radius=g.radius, height=2.0 * g.halfLength, sections=128)
        return [Part(m, kind, (g.radius, g.halfLength))]
    if kind == "Capsule":
        m = trimesh.creation.capsule(height=2.0 * g.halfLength, radius=g.radius, count=[64, 64])
        return [Part(m, kind, (g.radius, g.halfLength))]
    m = trimesh.load(go.meshPath, force="mesh")
    m.apply_scale(np.asarray(go.meshScale))
    pieces = m.split(only_watertight=False)
    if 1 < len(pieces) <= 64 and all(p.is_watertight for p in pieces):
        for p in pieces:
            if p.volume < 0:
                p.invert()
        return [Part(p) for p in pieces]
    return [Part(m)]


def holds(part, pts):
    """Whether a part (or a closed skin shell) holds each point."""
    if isinstance(part, Part):
        return part.holds(pts)
    if not part.is_watertight:
        return np.zeros(len(pts), dtype=bool)
    return part.contains(pts)


def outer_samples(parts, k, n, rng):
    """n area-uniform samples of parts[k], less those another part covers."""
    pts, faces = trimesh.sample.sample_surface(parts[k].mesh, n, seed=rng)
    normals = parts[k].mesh.face_normals[faces]
    keep = np.ones(len(pts), dtype=bool)
    for j, other in enumerate(parts):
        if j == k:
            continue
        lo, hi = other.mesh.bounds
        near = np.all((pts >= lo - NUDGE) & (pts <= hi + NUDGE), axis=1)
        if near.any():
            q, qn = pts[near], normals[near]
            keep[near] &= ~(holds(other, q) | holds(other, q + NUDGE * qn))
    return pts[keep]


def shells(mesh):
    """Connected components by the file's vertex indices, in file order."""
    faces = mesh.faces
    n = len(mesh.vertices)
    parent = np.arange(n)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for f in faces:
        ra, rb, rc = find(f[0]), find(f[1]), find(f[2])
        parent[rb] = ra
        parent[find(rc)] = ra
    roots = np.array([find(f[0]) for f in faces])
    out = []
    for r in sorted(set(roots), key=lambda r: min(faces[roots == r].min(axis=1))):
        sel = faces[roots == r]
        used = np.unique(sel)
        remap = -np.ones(n, dtype=np.int64)
        remap[used] = np.arange(len(used))
        out.append(trimesh.Trimesh(mesh.vertices[used], remap[sel], process=False))
    return out


def stats(d):
    d = np.sort(np.asarray(d)) * 1e3
    if len(d) == 0:
        return {"mean": 0.0, "p95": 0.0, "max": 0.0}
    return {
        "mean": float(d.mean()),
        "p95": float(d[max(int(np.ceil(0.95 * len(d))), 1) - 1]),
        "max": float(d[-1]),
    }


def shell_names(coat):
    """The link of each shell, in file order: a link coated with several tubes (its groups of
    parts, `pieces`) has that many shells, one after another."""
    return [l["name"] for l in coat["links"] if l["coated"] for _ in range(max(l.get("pieces", 1), 1))]


def closed_only(directory):
    import pathlib

    for obj in sorted(pathlib.Path(directory).glob("*.obj")):
        coat = json.load(open(obj.with_suffix(".json")))
        coated = shell_names(coat)
        shell_list = shells(trimesh.load(obj, force="mesh", process=False))
        bad = [
            name
            for name, sh in zip(coated, shell_list)
            if not (sh.is_watertight and sh.is_winding_consistent and sh.volume > 0)
        ]
        print(json.dumps({"robot": obj.stem, "shells": len(shell_list), "coated": len(coated), "not_closed": bad}))


def main():
    if sys.argv[1] == "--closed-only":
        return closed_only(sys.argv[2])
    urdf, obj, coat_json = sys.argv[1:4]
    dirs = sys.argv[4:]
    model = pin.buildModelFromUrdf(urdf)
    geom = pin.buildGeomFromUrdf(model, urdf, pin.COLLISION, package_dirs=dirs)
    data = model.createData()
    gdata = pin.GeometryData(geom)
    # soft_skin's rest pose: the neutral configuration with each limited 1-DOF joint whose range
    # leaves 0 out on its nearest limit (where a scene starts it; the Panda's fourth joint).
    q = pin.neutral(model)
    for j in model.joints[1:]:
        if j.nq != 1:
            continue
        lo, hi = model.lowerPositionLimit[j.idx_q], model.upperPositionLimit[j.idx_q]
        if np.isfinite(lo) and np.isfinite(hi) and lo < hi:
            q[j.idx_q] = min(max(q[j.idx_q], lo), hi)
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    pin.updateGeometryPlacements(model, data, geom, gdata, q)
    parts = {}
    for k, go in enumerate(geom.geometryObjects):
        link = model.frames[go.parentFrame].name
        for part in parts_of(go):
            part.place(gdata.oMg[k].homogeneous)
            parts.setdefault(link, []).append(part)

    coat = json.load(open(coat_json))
    names = shell_names(coat)
    coated = [l["name"] for l in coat["links"] if l["coated"]]
    skin = trimesh.load(obj, force="mesh", process=False)
    shell_list = shells(skin)
    out = {"shells": len(shell_list), "coated": len(names), "not_closed": [], "links": {}}
    # Each link's shells (several for a link coated with one tube per group of parts).
    by_link = {}
    for name, shell in zip(names, shell_list):
        closed = bool(shell.is_watertight and shell.is_winding_consistent and shell.volume > 0)
        if not closed:
            out["not_closed"].append(name)
        by_link.setdefault(name, []).append(shell)
    rng = np.random.default_rng(1)
    sides = []
    for name in coated:
        if name not in parts or name not in by_link:
            continue  # coated from its inertia: no URDF geometry to compare with
        pieces = by_link[name]
        # One skin: its pieces together; a sample of one piece inside another is not on it.
        shell = trimesh.util.concatenate(pieces) if len(pieces) > 1 else pieces[0]
        ps = parts[name]
        density = SAMPLES / shell.area
        g_pts = np.concatenate(
            [outer_samples(ps, i, max(int(round(p.mesh.area * density)), 1), rng) for i, p in enumerate(ps)]
        )
        s_pts = []
        for k, piece in enumerate(pieces):
            pts, _ = trimesh.sample.sample_surface(piece, max(int(round(piece.area * density)), 1), seed=rng)
            keep = np.ones(len(pts), dtype=bool)
            for j, other in enumerate(pieces):
                if j != k:
                    keep &= ~holds(other, pts)
            s_pts.append(pts[keep])
        s_pts = np.concatenate(s_pts)
        sides.append((name, pieces, ps, trimesh.util.concatenate([p.mesh for p in ps]), g_pts, s_pts))
    # The robot: distances to the nearest of all links' surfaces, the other links' through a
    # k-d tree of dense samples of their surfaces (an upper bound within the samples' spacing,
    # about 1 mm); samples another link's skin (or part) holds are not on the outer surface.
    dense = 1.0e6  # samples per m²
    trees_g, trees_s = [], []
    for name, pieces, ps, union, _, _ in sides:
        pg = np.concatenate([trimesh.sample.sample_surface(p.mesh, max(int(p.mesh.area * dense), 10), seed=rng)[0] for p in ps])
        psk = np.concatenate([trimesh.sample.sample_surface(sh, max(int(sh.area * dense), 10), seed=rng)[0] for sh in pieces])
        trees_g.append(cKDTree(pg))
        trees_s.append(cKDTree(psk))
    all_sg, all_gs = [], []
    for i, (name, pieces, ps, union, g_pts, s_pts) in enumerate(sides):
        _, sg, _ = trimesh.proximity.closest_point(union, s_pts)
        gs = np.min([trimesh.proximity.closest_point(sh, g_pts)[1] for sh in pieces], axis=0)
        out["links"][name] = {"skin_to_geometry": stats(sg), "geometry_to_skin": stats(gs)}
        s_hidden = np.zeros(len(s_pts), dtype=bool)
        g_hidden = np.zeros(len(g_pts), dtype=bool)
        rsg, rgs = sg.copy(), gs.copy()
        for j, (_, opieces, ops, _, _, _) in enumerate(sides):
            if j == i:
                continue
            for oshell in opieces:
                lo, hi = oshell.bounds
                near = np.all((s_pts >= lo) & (s_pts <= hi), axis=1)
                if near.any():
                    s_hidden[near] |= holds(oshell, s_pts[near])
            for p in ops:
                lo, hi = p.mesh.bounds
                near = np.all((g_pts >= lo) & (g_pts <= hi), axis=1)
                if near.any():
                    g_hidden[near] |= holds(p, g_pts[near])
            rsg = np.minimum(rsg, trees_g[j].query(s_pts)[0])
            rgs = np.minimum(rgs, trees_s[j].query(g_pts)[0])
        all_sg.append(rsg[~s_hidden])
        all_gs.append(rgs[~g_hidden])
    out["robot"] = {
        "skin_to_geometry": stats(np.concatenate(all_sg) if all_sg else []),
        "geometry_to_skin": stats(np.concatenate(all_gs) if all_gs else []),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
