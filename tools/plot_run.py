#!/usr/bin/env python3
"""Plots of one SIL run (docs/sil.md, "Plots").

Usage: python3 tools/plot_run.py DIR

Reads DIR/timeseries.csv and DIR/summary.json written by `adcs-sim run --out DIR`
and writes, next to them:
  attitude_error.png   estimator attitude error against truth over the run, eclipses
                       shaded, mode changes marked
  sun_error_hist.png   sun-vector error of the firmware's photodiode solution, sunlit
                       steps, before and after the photodiode calibration converged
  detumble_rate.png    true body rate during detumbling, with the threshold
  mag_residuals.png    magnetometer magnitude residual |m| - |B_true| before
                       calibration (raw readings) and after (corrected with the
                       firmware's estimate from summary.json)
and DIR/plots.txt (the names written). Needs matplotlib (Debian python3-matplotlib);
exits with status 3 when it is missing, 2 on a bad argument.
"""
import csv
import json
import math
import os
import sys

MODES = ["BOOT", "SAFE", "DETUMBLE", "MAG_CAL", "DIODE_CAL", "ESTIMATE", "SUN_POINT", "NADIR_POINT"]
CONVERGED = 3


def read_columns(path, names):
    cols = {n: [] for n in names}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            for n in names:
                cols[n].append(float(row[n]))
    return cols


def mag_apply(p, m):
    """B = T^-1 (m - bias), T lower-triangular (host_sim/include/adcs_sim/sensors/magnetometer.hpp)."""
    a, b, c = p["a"], p["b"], p["c"]
    rho, phi, lam = (math.radians(p[k]) for k in ("rho_deg", "phi_deg", "lambda_deg"))
    t = [[a, 0.0, 0.0],
         [b * math.sin(rho), b * math.cos(rho), 0.0],
         [c * math.sin(lam), c * math.sin(phi) * math.cos(lam), c * math.cos(phi) * math.cos(lam)]]
    v = [m[i] - p["bias_nT"][i] for i in range(3)]
    x0 = v[0] / t[0][0]
    x1 = (v[1] - t[1][0] * x0) / t[1][1]
    x2 = (v[2] - t[2][0] * x0 - t[2][1] * x1) / t[2][2]
    return (x0, x1, x2)


def main(argv):
    if len(argv) != 2 or not os.path.isdir(argv[1]):
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    out = argv[1]
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_run: matplotlib is not installed (Debian: python3-matplotlib; make deps)",
              file=sys.stderr)
        return 3
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    names = ["t_s", "mode", "shadow", "rate_deg_s", "att_err_deg", "sun_err_deg",
             "diode_cal_state", "mag_x_nT", "mag_y_nT", "mag_z_nT", "b_x_B_nT", "b_y_B_nT",
             "b_z_B_nT", "coil_on", "valid"]
    c = read_columns(os.path.join(out, "timeseries.csv"), names)
    t = c["t_s"]
    title = summary.get("scenario", "SIL run")
    written = []

    def save(fig, name):
        fig.tight_layout()
        fig.savefig(os.path.join(out, name), dpi=110)
        plt.close(fig)
        written.append(name)

    def shade_eclipse(ax):
        start = None
        for i, s in enumerate(c["shadow"]):
            dark = s < 0.5
            if dark and start is None:
                start = t[i]
            if (not dark or i == len(t) - 1) and start is not None:
                ax.axvspan(start, t[i], color="0.85", lw=0)
                start = None

    def mark_modes(ax):
        for e in summary.get("modes", []):
            ax.axvline(e["t_s"], color="tab:purple", lw=0.6, ls=":")
            ax.text(e["t_s"], 1.0, " " + e["mode"], rotation=90, va="top", ha="left",
                    fontsize=7, color="tab:purple", transform=ax.get_xaxis_transform())

    # 1. Attitude error.
    fig, ax = plt.subplots(figsize=(9, 4))
    shade_eclipse(ax)
    te = [(x, e) for x, e in zip(t, c["att_err_deg"]) if math.isfinite(e) and e > 0]
    if te:
        ax.semilogy([x for x, _ in te], [e for _, e in te], lw=0.6, color="tab:blue")
    mark_modes(ax)
    a = summary.get("attitude_error_deg", {})
    fmt = lambda v: "n/a" if v is None else "%.2f deg" % v
    ax.set_title("%s: attitude estimate error (sunlit RMS %s, eclipse RMS %s, p95 %s)"
                 % (title, fmt(a.get("sunlit_rms")), fmt(a.get("eclipse_rms")), fmt(a.get("p95"))),
                 fontsize=9)
    ax.set_xlabel("time [s] (grey: eclipse)")
    ax.set_ylabel("error [deg]")
    save(fig, "attitude_error.png")

    # 2. Sun-vector error before and after the photodiode calibration.
    before = [e for e, s in zip(c["sun_err_deg"], c["diode_cal_state"])
              if math.isfinite(e) and int(s) != CONVERGED]
    after = [e for e, s in zip(c["sun_err_deg"], c["diode_cal_state"])
             if math.isfinite(e) and int(s) == CONVERGED]
    fig, ax = plt.subplots(figsize=(7, 4))
    hi = max(before + after + [1.0])
    bins = [hi * k / 60.0 for k in range(61)]
    d = summary.get("diode_cal", {})
    for data, key, label, colour in ((before, "sun_error_before_deg", "before", "tab:red"),
                                     (after, "sun_error_after_deg", "after", "tab:green")):
        if data:
            st = d.get(key, {})
            ax.hist(data, bins=bins, alpha=0.6, color=colour,
                    label="%s calibration: mean %.2f, std %.2f deg (n = %d)"
                    % (label, st.get("mean") or 0.0, st.get("std") or 0.0, len(data)))
    ax.set_title("%s: sun-vector error, sunlit steps" % title, fontsize=9)
    ax.set_xlabel("angle between estimated and true sun vector [deg]")
    ax.set_ylabel("steps")
    if before or after:
        ax.legend(fontsize=8)
    save(fig, "sun_error_hist.png")

    # 3. Angular rate during detumbling.
    fig, ax = plt.subplots(figsize=(8, 4))
    end = summary.get("detumble_time_s")
    t_end = min(t[-1], (end * 1.5 + 600.0) if end is not None else t[-1])
    idx = [i for i, x in enumerate(t) if x <= t_end]
    ax.plot([t[i] for i in idx], [c["rate_deg_s"][i] for i in idx], lw=0.8, color="tab:blue",
            label="true |omega|")
    thr = summary.get("detumble", {}).get("threshold_deg_s")
    if thr is not None:
        ax.axhline(thr, color="tab:red", ls="--", lw=0.8, label="threshold %.2f deg/s" % thr)
    if end is not None:
        ax.axvline(end, color="tab:green", lw=0.8, label="detumbled at %.0f s" % end)
    ax.set_yscale("log")
    ax.set_title("%s: body rate during detumbling" % title, fontsize=9)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("rate [deg/s]")
    ax.legend(fontsize=8)
    save(fig, "detumble_rate.png")

    # 4. Magnetometer residuals.
    est = summary.get("mag_cal", {}).get("estimated")
    rt, raw, cal = [], [], []
    for i in range(len(t)):
        if int(c["coil_on"][i]) != 0 or (int(c["valid"][i]) & 1) == 0:
            continue
        m = (c["mag_x_nT"][i], c["mag_y_nT"][i], c["mag_z_nT"][i])
        bref = math.sqrt(c["b_x_B_nT"][i] ** 2 + c["b_y_B_nT"][i] ** 2 + c["b_z_B_nT"][i] ** 2)
        rt.append(t[i])
        raw.append(math.sqrt(sum(v * v for v in m)) - bref)
        if est is not None:
            cal.append(math.sqrt(sum(v * v for v in mag_apply(est, m))) - bref)
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(rt, raw, ",", color="tab:red", label="raw readings")
    if cal:
        ax.plot(rt, cal, ",", color="tab:green", label="corrected with the firmware's estimate")
    mc = summary.get("mag_cal", {})
    ax.set_title("%s: magnetometer |m| - |B| (rms before %s, after %s)"
                 % (title, "n/a" if mc.get("residual_before_nT") is None
                    else "%.0f nT" % mc["residual_before_nT"],
                    "n/a" if mc.get("residual_after_nT") is None
                    else "%.0f nT" % mc["residual_after_nT"]), fontsize=9)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("residual [nT]")
    ax.legend(fontsize=8, markerscale=20)
    save(fig, "mag_residuals.png")

    with open(os.path.join(out, "plots.txt"), "w") as f:
        f.write("\n".join(written) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
