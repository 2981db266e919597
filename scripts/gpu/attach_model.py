# Puts /model back into a results file reduced on the device (reduce.py drops it): python3
# attach_model.py MODEL.h5 REDUCED.h5 (the model file the run was made from, meshed here).
import sys
import h5py

model, results = sys.argv[1], sys.argv[2]
with h5py.File(model, "r") as m, h5py.File(results, "r+") as r:
    if "model" in r:
        sys.exit("attach_model: %s already has /model" % results)
    g = r.create_group("model")
    for k in m.attrs:
        g.attrs.create(k, m.attrs[k], dtype=m.attrs.get_id(k).dtype)
    for k in m:
        m.copy(k, g)
