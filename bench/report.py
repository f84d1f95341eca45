"""bench/run.sh's Python side (Debian's /usr/bin/python3: numpy, PIL and matplotlib come with paraview).

    report.py view DIR FIELD OPACITY     reads DIR/info.json (shellmarch info) and DIR/bounds.json
                                         (paraview_bounds.py); writes DIR/tf.json; prints
                                         "CAMERA UNIT_DISTANCE DT"
    report.py table RUN_DIR RESULTS_DIR  reads RUN_DIR/cases.tsv and each case's outputs; writes
                                         RESULTS_DIR/table.md, results.json and frame_time_NAME.png

The view is shellmarch's default: fovy 30, the bounding sphere filling the view, the eye along
(0.6, 0.35, 1) from the centre, up +y. The transfer function: cool to warm (RGB interpolation) over
the field's range, opacity ramp 0 -> OPACITY over the same range. Unit distance: bounds diagonal /
cbrt(cells) (ParaView's and shellmarch's default); dt: bounds diagonal / 500 (shellmarch's default).
"""
import json
import math
import os
import statistics
import sys

# shellmarch itself, once per traversal: (key, label, file prefix in each case's folder).
OURS = [("shellmarch", "shellmarch ray-query", "sm"), ("shellmarch_pipeline", "shellmarch pipeline", "smp"),
        ("shellmarch_compute", "shellmarch compute", "smc"), ("shellmarch_point_query", "shellmarch point-query", "smq"),
        ("shellmarch_auto", "shellmarch default (no --traversal)", "sma")]
PEERS = [("projected", "Projected Tetra"), ("resample", "Resample To Image"), ("bunyk", "Bunyk ray cast")]


def view(d, field, opacity):
    info = json.load(open(os.path.join(d, "info.json")))
    # ParaView's bounds and ranges of the file it reads; without peers, shellmarch info's (its
    # ranges over every timestep).
    b = load_json(os.path.join(d, "bounds.json")) or {
        "bounds": info["bounds"], "ranges": {f["name"]: f["range"] for f in info["fields"]}}
    if field not in b["ranges"]:
        sys.exit("run.sh: no point field %r; point fields: %s" % (field, sorted(b["ranges"])))
    lo, hi = b["ranges"][field]
    if not hi > lo:
        hi = lo + 1.0
    mn, mx = b["bounds"][0::2], b["bounds"][1::2]
    diag = math.sqrt(sum((q - p) ** 2 for p, q in zip(mn, mx)))
    centre = [0.5 * (p + q) for p, q in zip(mn, mx)]
    fovy = 30.0
    dist = 0.5 * diag / math.sin(math.radians(fovy) / 2)
    d3 = [0.6, 0.35, 1.0]
    n = math.sqrt(sum(v * v for v in d3))
    eye = [c + dist * v / n for c, v in zip(centre, d3)]
    g = lambda v: ",".join("%.9g" % x for x in v)
    camera = "%s:%s:0,1,0:%g" % (g(eye), g(centre), fovy)
    mid = 0.5 * (lo + hi)
    tf = [{"Name": "bench cool to warm", "ColorSpace": "RGB",
           "RGBPoints": [lo, 0.231373, 0.298039, 0.752941, mid, 0.865003, 0.865003, 0.865003,
                         hi, 0.705882, 0.0156863, 0.14902],
           "Points": [lo, 0.0, 0.5, 0.0, hi, float(opacity), 0.5, 0.0]}]
    json.dump(tf, open(os.path.join(d, "tf.json"), "w"), indent=1)
    print(camera, "%.9g" % (diag / info["cell_count"] ** (1 / 3)), "%.9g" % (diag / 500))


def read(path):
    try:
        with open(path) as f:
            return f.read().strip()
    except OSError:
        return ""


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def image_error(png, oracle_rgb):
    """mean and p99 of |delta| over the RGB channels of the 8-bit images, in 1/255."""
    import numpy as np
    from PIL import Image
    if not os.path.exists(png):
        return None
    a = np.asarray(Image.open(png).convert("RGB")).astype(np.int32)
    if a.shape != oracle_rgb.shape:
        return None
    d = np.abs(a - oracle_rgb).ravel()
    return {"mean": float(d.mean()), "p99": float(np.sort(d)[int(0.99 * (d.size - 1))])}


def oracle_rgb(raw, width, height):
    """The oracle's float RGBA (premultiplied, no background) over black, in 8 bits as shellmarch writes PNGs."""
    import numpy as np
    a = np.fromfile(raw, dtype=np.float32)
    if a.size != width * height * 4:
        return None
    rgb = a.reshape(height, width, 4)[:, :, :3]
    return (np.clip(rgb, 0.0, 1.0) * 255.0 + 0.5).astype(np.int32)


def median_after_first(values):
    """(median of the frames after the first, True) or (the first frame, False) when there is one only."""
    return (statistics.median(values[1:]), True) if len(values) > 1 else (values[0], False)


def collect(run_dir):
    cases = []
    for line in open(os.path.join(run_dir, "cases.tsv")):
        name, size, cdir = line.rstrip("\n").split("\t")
        ddir = os.path.dirname(cdir)
        w, h = (int(v) for v in size.split("x"))
        info = load_json(os.path.join(ddir, "info.json")) or {}
        c = {"dataset": name, "size": size, "width": w, "height": h, "dir": cdir,
             "cells": info.get("cell_count"), "cell_types": {k: v for k, v in info.get("cells", {}).items() if v}}
        for key, _, prefix in OURS:
            sm = load_json(os.path.join(cdir, prefix + "_stats.json"))
            status = read(os.path.join(cdir, prefix + ".status"))
            if not status:
                continue
            c[key] = {"status": status}
            if sm and status == "ok":
                f = sm["frames"]
                ms, warm = median_after_first([x["frame_ms"] for x in f])
                c[key].update({
                    "frame_ms": ms, "warm": warm, "device": sm.get("device"), "traversal": sm.get("traversal"),
                    "traversal_bytes": sm.get("memory", {}).get("traversal_bytes"),
                    "shell_xor_bytes": sm.get("memory", {}).get("shell_bytes", 0) + sm.get("memory", {}).get("elements_compact_bytes", 0),
                    "dt": sm.get("dt"), "unit_distance": sm.get("unit_distance"), "frames_ms": [x["frame_ms"] for x in f],
                    **{k: median_after_first([x[k] for x in f])[0] for k in ("integrate_ms", "compact_ms", "composite_ms")}})
        for key, _ in PEERS:
            status = read(os.path.join(cdir, "pv_%s.status" % key))
            if not status:
                continue
            p = {"status": status}
            j = load_json(os.path.join(cdir, "pv_%s.json" % key))
            if j and status == "ok":
                times = [j["first_ms"]] + j["frames_ms"]
                p.update({"frame_ms": median_after_first(times)[0], "warm": len(times) > 1, "first_ms": j["first_ms"],
                          "load_ms": j["load_ms"], "frames_ms": j["frames_ms"], "vtk_mapper": j.get("vtk_mapper"),
                          "sampling_dimensions": j.get("sampling_dimensions"), "gl_renderer": j.get("gl_renderer"),
                          "gl_version": j.get("gl_version")})
            c[key] = p
        c["oracle"] = {"status": read(os.path.join(cdir, "oracle.status")) or "oracle not built"}
        rgb = None
        if c["oracle"]["status"] == "ok":
            rgb = oracle_rgb(os.path.join(cdir, "oracle.raw"), w, h)
            o = load_json(os.path.join(cdir, "oracle.json")) or {}
            c["oracle"]["total_ms"] = o.get("total_ms")
            if rgb is None:
                c["oracle"]["status"] = "oracle image unreadable"
        for key, png in [(k, p + "_0.png") for k, _, p in OURS] + [(k, "pv_%s.png" % k) for k, _ in PEERS]:
            if key in c and c[key]["status"] == "ok" and rgb is not None:
                c[key]["error"] = image_error(os.path.join(cdir, png), rgb)
        cases.append(c)
    return cases


def fmt_ms(r):
    if r is None:
        return "-"
    if r["status"] != "ok":
        return r["status"]
    return "%s%s" % ("{:,.0f}".format(r["frame_ms"]) if r["frame_ms"] >= 10 else "%.1f" % r["frame_ms"],
                     "" if r["warm"] else "*")


def fmt_err(r, oracle_status):
    if r is None:
        return "-"
    if oracle_status != "ok":
        return oracle_status
    if r["status"] != "ok":
        return "-"
    e = r.get("error")
    return "%.2f / %.0f" % (e["mean"], e["p99"]) if e else "no image"


def cells_text(c):
    if c["cells"] is None:
        return "?"
    kind = "tets" if list(c["cell_types"]) == ["tetra"] else "hexes" if list(c["cell_types"]) == ["hexahedron"] else "mixed"
    return "{:,} {}".format(c["cells"], kind)


def plots(cases, results_dir, provenance, limit_s):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import matplotlib.ticker
    except ImportError:
        print("run.sh: no matplotlib for /usr/bin/python3: plots not written", file=sys.stderr)
        return []
    for old in os.listdir(results_dir):  # plots of datasets that this run left out would be stale
        if old.startswith("frame_time_") and old.endswith(".png"):
            os.remove(os.path.join(results_dir, old))
    written = []
    series = [(k, label, m, "-") for (k, label, _), m in zip(OURS, "ovxP")] + [(k, "ParaView " + label, m, "--")
                                                                             for (k, label), m in zip(PEERS, "s^D")]
    for name in dict.fromkeys(c["dataset"] for c in cases):
        rows = [c for c in cases if c["dataset"] == name]
        fig, ax = plt.subplots(figsize=(6.4, 4.6))
        for key, label, marker, style in series:
            xs = [c["width"] for c in rows if key in c and c[key]["status"] == "ok"]
            ys = [c[key]["frame_ms"] for c in rows if key in c and c[key]["status"] == "ok"]
            over = [c["width"] for c in rows if key in c and c[key]["status"].startswith("over limit")]
            if xs:
                line, = ax.plot(xs, ys, marker=marker, linestyle=style, label=label)
                colour = line.get_color()
            else:
                colour = None
            if over:
                ax.plot(over, [limit_s * 1e3] * len(over), marker=marker, linestyle="none", markerfacecolor="none",
                        color=colour, label="%s: over limit (%g s)" % (label, limit_s))
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        label = matplotlib.ticker.FuncFormatter(lambda v, _: "{:,.0f}".format(v) if v >= 1 else "%g" % v)
        ax.yaxis.set_major_formatter(label)
        ax.yaxis.set_minor_formatter(matplotlib.ticker.FuncFormatter(
            lambda v, _: label(v) if round(v / 10 ** math.floor(math.log10(v))) in (2, 5) else ""))
        sizes = sorted({c["width"] for c in rows})
        ax.set_xticks(sizes)
        ax.set_xticklabels(["%d²" % s for s in sizes])
        ax.set_xlabel("image size (square)")
        ax.set_ylabel("frame time, ms (median after the first orbit frame)")
        ax.set_title("%s (%s)" % (name, cells_text(rows[0])))
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        fig.text(0.01, 0.005, provenance, fontsize=6, va="bottom", wrap=True)
        fig.tight_layout(rect=(0, 0.06, 1, 1))
        path = os.path.join(results_dir, "frame_time_%s.png" % name)
        fig.savefig(path, dpi=120)
        plt.close(fig)
        written.append(os.path.basename(path))
    return written


def table(run_dir, results_dir):
    cases = collect(run_dir)
    meta = {k: read(os.path.join(run_dir, k + ".txt")) for k in ("invocation", "date", "machine", "limit_s", "frames")}
    limit_s = float(meta["limit_s"] or 0)
    device = next((c[k]["device"] for c in cases for k, _, _ in OURS if c.get(k, {}).get("device")), "?")
    gl = next((c[k]["gl_renderer"] for c in cases for k, _ in PEERS if c.get(k, {}).get("gl_renderer")), None)
    machine = "%s; Vulkan: %s%s" % (meta["machine"], device, "; ParaView OpenGL: %s" % gl if gl else "")
    provenance = "%s | %s | %s" % (meta["invocation"], machine, meta["date"])
    figures = plots(cases, results_dir, provenance, limit_s)

    peers = [(k, label) for k, label in PEERS if any(k in c for c in cases)]
    ours = [(k, label) for k, label, _ in OURS if any(k in c for c in cases)]
    projected = any(k == "projected" for k, _ in peers)
    head = ["dataset", "cells", "size"] + ["%s ms" % label for _, label in ours] + ["%s ms" % label for _, label in peers]
    if projected:
        head += ["Projected Tetra / %s" % label for _, label in ours]
    head += ["error %s" % label for _, label in ours] + ["error %s" % label for _, label in peers]
    lines = ["# shellmarch against ParaView 5.11", "",
             "`%s`" % meta["invocation"], "",
             "- date: %s" % meta["date"],
             "- machine: %s" % machine,
             "- frames: an orbit of %s frames per (dataset, size), the camera turning 360/%s degrees about the "
             "look-at point around its up vector between frames; times are the median frame after the first "
             "(* where there is one frame only: the first, set-up included)" % (meta["frames"], meta["frames"]),
             "- ParaView peers: pvbatch under xvfb-run, one process per (dataset, size, peer), limited to %g s "
             "each (loading included)" % limit_s, "",
             "| " + " | ".join(head) + " |", "|" + "|".join("---" if i < 3 else "---:" for i in range(len(head))) + "|"]
    for c in cases:
        row = [c["dataset"], cells_text(c), c["size"]] + [fmt_ms(c.get(k)) for k, _ in ours] + [fmt_ms(c.get(k)) for k, _ in peers]
        if projected:
            pt = c.get("projected")
            for k, _ in ours:
                sm = c.get(k)
                row.append("%.2f" % (pt["frame_ms"] / sm["frame_ms"]) if pt and pt["status"] == "ok" and sm and sm["status"] == "ok"
                           else "-")
        row += [fmt_err(c.get(k), c["oracle"]["status"]) for k, _ in ours] + [fmt_err(c.get(k), c["oracle"]["status"]) for k, _ in peers]
        lines.append("| " + " | ".join(row) + " |")
    lines += ["",
              "shellmarch ms: `frame_ms` of `render --orbit N --stats --traversal T` (integrate + compact + composite "
              "on the Vulkan device, no loading); ray-query finds shell entries and exits with VK_KHR_ray_query, "
              "pipeline with traces from a ray-generation shader, compute with a BVH searched in a compute shader; "
              "point-query is `--sampler point-query`, each sample located on its own in a BVH of element boxes. "
              "ParaView ms: Render() plus glFinish. Projected Tetra / shellmarch above 1: "
              "shellmarch is faster. Resample To Image resamples onto a %s grid (ParaView's default "
              "SamplingDimensions) once, in its first frame, then ray casts that image with vtkSmartVolumeMapper. "
              "Bunyk ray cast is vtkUnstructuredGridVolumeRayCastMapper, on the CPU." %
              "x".join(str(v) for v in next((c["resample"]["sampling_dimensions"] for c in cases
                                              if c.get("resample", {}).get("sampling_dimensions")), [128, 128, 128])),
              "",
              "Error: frame 0 of each renderer against the VTK oracle's image of the same frame "
              "(`build/bench_oracle_image`: VTK's own cell location and interpolation at shellmarch's sample points "
              "t = k dt, tests/oracle/vtk_oracle.h), both 8-bit RGB over black: mean / p99 of |delta| over the RGB "
              "channels of all pixels, in 1/255. 'oracle not built': build the bench_oracle_image target.",
              ""]
    if any(c.get(k, {}).get("traversal_bytes") for c in cases for k, _ in ours):
        mb = lambda v: "%.2f MB" % (v / 1e6) if v else "-"
        lines += ["Search structures (`memory.traversal_bytes` of `--stats`): the BLAS, their index buffers and the TLAS "
                  "(ray-query, pipeline), the shell BVH (compute), the element BVH with the elements' vertex lists "
                  "(point-query); beside them the marcher's shells and XOR records.", "",
                  "| dataset | " + " | ".join(label for _, label in ours) + " | shells + XOR records |",
                  "|---|" + "---:|" * (len(ours) + 1)]
        for c in cases:
            shell = next((c[k]["shell_xor_bytes"] for k, _ in ours if c.get(k, {}).get("shell_xor_bytes")), 0)
            lines.append("| %s | %s | %s |" % (c["dataset"], " | ".join(mb(c.get(k, {}).get("traversal_bytes")) for k, _ in ours),
                                               mb(shell)))
        lines.append("")
    if figures:
        lines += ["Plots: " + ", ".join("[%s](%s)" % (f, f) for f in figures), ""]
    lines += ["## Commands", "", "```"] + read(os.path.join(run_dir, "commands.txt")).splitlines() + ["```", ""]
    text = "\n".join(lines)
    with open(os.path.join(results_dir, "table.md"), "w") as f:
        f.write(text)
    with open(os.path.join(results_dir, "results.json"), "w") as f:
        json.dump({"meta": meta, "machine": machine, "cases": cases}, f, indent=1)
    print(text)


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "view":
        view(*sys.argv[2:5])
    elif len(sys.argv) == 4 and sys.argv[1] == "table":
        table(*sys.argv[2:4])
    else:
        sys.exit(__doc__)
