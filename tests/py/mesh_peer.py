"""Independent readings of COLLADA collision meshes, for soft_skin's own COLLADA reader to be
compared with: trimesh's (pycollada inside) and coal's MeshLoader (assimp inside; the loader
Pinocchio builds collision models with).

usage: mesh_peer.py SHARE   every distinct `.dae` a `<collision>` of a URDF under
                            SHARE/example-robot-data/robots names (package:// resolved in SHARE)
Prints one JSON line per file: its path, and for each reader ("trimesh", "coal"): triangles,
area (m²), |volume| (m³), bounds min / max (m) of the triangles' corners.
"""
import glob
import json
import os
import re
import sys

import coal
import numpy as np
import trimesh


def collision_daes(share):
    found = set()
    for urdf in sorted(glob.glob(os.path.join(share, "example-robot-data/robots/**/*.urdf"), recursive=True)):
        text = open(urdf, errors="replace").read()
        for block in re.findall(r"<collision.*?</collision>", text, re.S):
            for uri in re.findall(r'filename="([^"]+\.dae)"', block, re.I):
                path = os.path.join(share, uri[len("package://"):]) if uri.startswith("package://") else uri
                if os.path.exists(path):
                    found.add(os.path.normpath(path))
    return sorted(found)


def figures(v, t):
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    used = v[np.unique(t)]
    return {
        "triangles": int(len(t)),
        "area": float(0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()),
        "volume": float(abs(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)),
        "min": used.min(axis=0).tolist(),
        "max": used.max(axis=0).tolist(),
    }


def main():
    for path in collision_daes(sys.argv[1]):
        bvh = coal.MeshLoader().load(path, np.ones(3))
        v = np.asarray(bvh.vertices())
        t = np.array([[bvh.tri_indices(i)[k] for k in range(3)] for i in range(bvh.num_tris)])
        mesh = trimesh.load(path, force="mesh", process=False)
        print(json.dumps({
            "path": path,
            "coal": figures(v, t),
            "trimesh": figures(np.asarray(mesh.vertices), np.asarray(mesh.faces)),
        }))


if __name__ == "__main__":
    main()
