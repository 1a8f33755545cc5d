"""The debrief figure of a flight's columns (core/flight_log.py: the CSV's, or a bag's read into them),
drawn by matplotlib: for parafoil-plot, parafoil-report's stages and parafoil-sim-run --plot."""
import numpy as np


def stages(cols):
    """[(t_s, words)] where the phase, canopy or malfunction changes (a jump's stages: freefall,
    deploying main, flying main line_over, ...), the first row's included."""
    keys = [k for k in ("phase", "canopy", "malfunction") if k in cols]
    out = []
    for i in range(len(cols["t_s"])):
        words = " ".join(str(cols[k][i]) for k in keys if str(cols[k][i]) != "none")
        if not out or out[-1][1] != words:
            out.append((float(cols["t_s"][i]), words))
    return out


def plot_flight(cols, path, title):
    """Debrief figure: 3-D trajectory, ground track with the landing point, and altitude,
    airspeed, sink rate and toggles against time (the seed's Figs. 3-5, on one page)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = cols["t_s"]
    figure = plt.figure(figsize=(15, 8.5))
    figure.suptitle(title)
    axis3d = figure.add_subplot(2, 3, 1, projection="3d")
    axis3d.plot(cols["east_m"], cols["north_m"], cols["up_m"], lw=1.2)
    axis3d.set_xlabel("east [m]")
    axis3d.set_ylabel("north [m]")
    axis3d.set_zlabel("up [m]")
    axis3d.set_title("trajectory (map, ENU)")

    track = figure.add_subplot(2, 3, 2)
    track.plot(cols["east_m"], cols["north_m"], lw=1.2)
    track.plot(cols["east_m"][0], cols["north_m"][0], "go", label="start")
    landed = np.flatnonzero(cols["landed"] > 0)
    end = landed[0] if landed.size else -1
    track.plot(cols["east_m"][end], cols["north_m"][end], "rx" if landed.size else "ko", ms=10,
               label="landing" if landed.size else "end")
    track.set_aspect("equal", adjustable="datalim")
    track.set_xlabel("east [m]")
    track.set_ylabel("north [m]")
    track.set_title("ground track")
    track.legend()

    panels = [("altitude above ground [m]", [("up_m", None)]),
              ("airspeed [m/s]", [("airspeed_mps", None)]),
              ("sink rate [m/s]", [("vel_up_mps", -1.0)]),
              ("toggles [-] (0 up, 1 full brake)", [("toggle_left", None), ("toggle_right", None)])]
    for i, (label, series) in enumerate(panels):
        axis = figure.add_subplot(4, 3, [3, 6, 9, 12][i])
        for name, scale in series:
            axis.plot(t, cols[name] * (scale or 1.0), lw=1.0, label=name)
        axis.set_ylabel(label, fontsize=8)
        axis.grid(alpha=0.3)
        if len(series) > 1:
            axis.legend(fontsize=7)
        for change_s, _ in stages(cols)[1:]:
            axis.axvline(change_s, color="0.5", lw=0.6, ls=":")
        if i == 0:  # the stages, listed
            axis.text(0.99, 0.95, "\n".join(f"{t_s:6.1f} s  {words}" for t_s, words in stages(cols)),
                      transform=axis.transAxes, fontsize=6, family="monospace", va="top", ha="right",
                      bbox={"facecolor": "white", "alpha": 0.8, "lw": 0})
    axis.set_xlabel("t [s]")

    glide = figure.add_subplot(2, 3, 4)
    horizontal = np.hypot(cols["vel_east_mps"], cols["vel_north_mps"])
    glide.plot(t, horizontal, label="horizontal speed [m/s]")
    glide.plot(t, -cols["vel_up_mps"], label="sink rate [m/s]")
    glide.set_xlabel("t [s]")
    glide.legend(fontsize=8)
    glide.grid(alpha=0.3)
    glide.set_title("speeds over ground")

    attitude = figure.add_subplot(2, 3, 5)
    for name in ("roll_rad", "pitch_rad"):
        attitude.plot(t, np.degrees(cols[name]), label=name.replace("_rad", " [deg]"))
    attitude.plot(t, np.degrees(np.unwrap(cols["yaw_rad"])), label="yaw [deg] (0 east, ccw)")
    attitude.set_xlabel("t [s]")
    attitude.legend(fontsize=8)
    attitude.grid(alpha=0.3)
    attitude.set_title("attitude (REP-103)")
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)
