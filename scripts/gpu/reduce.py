# Copies a results file keeping /model, /summary and the interaction/fracture fields, gzip-compressed.
import sys, h5py

def cp(x, y):
    for k in x.attrs: y.attrs.create(k, x.attrs[k], dtype=x.attrs.get_id(k).dtype)

src, dst = sys.argv[1], sys.argv[2]
keep = {"damage", "break_time", "fracture_pressure", "aperture", "fracture_fluid"}
with h5py.File(src, "r") as a, h5py.File(dst, "w") as b:
    cp(a, b)
    for g in a:
        if g == "series":
            s = b.create_group("series")
            cp(a["series"], s)
            for n in a["series"]:
                o = s.create_group(n)
                cp(a["series"][n], o)
                for f in a["series"][n]:
                    if f in keep:
                        o.create_dataset(f, data=a["series"][n][f][()], compression="gzip", compression_opts=6, shuffle=True)
        elif g not in ("model", "xdmf"):  # the model is re-attached from the local model file
            a.copy(g, b)
