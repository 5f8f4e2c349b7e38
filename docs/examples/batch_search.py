"""Worked example: a batch table of objects and shape retrieval by invariants (docs/scale.md).
Writes a few object files and a table into the current directory.
"""

from pathlib import Path

import numpy as np

from invpose import datasets
from invpose.retrieval.batch import BatchOptions, read_table, run_batch
from invpose.retrieval.search import search
from invpose.rotations import random_rotoreflection

lib = Path("library")
lib.mkdir(exist_ok=True)
datasets.sample_mesh().export(lib / "bumpy.stl")
datasets.sample_mesh("isotropic").export(lib / "bumpy_whitened.stl")
pts, w = datasets.sample_points(n=500)
np.savetxt(lib / "cloud.csv", np.column_stack([pts, w]), delimiter=",", header="x,y,z,w", comments="")
(lib / "broken.stl").write_text("not a mesh")                 # a bad file: one row with its error

summary = run_batch(str(lib), "index.csv", BatchOptions(invariants=4, pose=True), progress=False)
print(f"{summary.processed} rows, {summary.failed} failed")
rows = {Path(r["file"]).name: r for r in read_table("index.csv")}
assert rows["broken.stl"]["ok"] is False and rows["bumpy.stl"]["ok"] is True
assert run_batch(str(lib), "index.csv", BatchOptions(invariants=4, pose=True), progress=False).skipped == 4

# A rotoreflected, scaled, moved copy finds its original first.
query = datasets.sample_mesh()
T = np.eye(4)
T[:3, :3] = 2.5 * random_rotoreflection(np.random.default_rng(2))
T[:3, 3] = [10.0, 0.0, -3.0]
query.apply_transform(T)
query.export("query.ply")
res = search("query.ply", "index.csv", k=3)
print([(Path(h.file).name, round(h.distance, 6)) for h in res.hits])
assert Path(res.hits[0].file).name == "bumpy.stl" and res.hits[0].distance < 1e-4  # STL stores float32 vertices
