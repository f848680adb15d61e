"""Fig. 6 and Fig. 7 of the paper from the simulated experiment, with matplotlib.

Fig. 6: the registered desired path P_r against the printed path P (the nozzle's positions from
the forward kinematics, every cycle). Fig. 7: the desired normals N_d against the measured tool
axes N, component by component, with the angular error between them.

    python python/examples/paper_figures.py --out figures          # the default scenario
    python python/examples/paper_figures.py --out figures --small  # a 4 mm × 3 mm raster
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ppfc_rs  # noqa: E402


def figure_6(run, file):
    """The registered desired path P_r and the printed path P, in 3-D (mm)."""
    desired = run.figures["registered_path"] * 1e3
    printed = run.log["tool_position"] * 1e3
    fig = plt.figure(figsize=(7, 5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(*desired.T, color="tab:blue", label="desired path $P_r$ (registered)")
    ax.plot(*printed.T, color="tab:red", linewidth=0.8, label="printed path $P$")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    rms = run.summary["position_error_mm"]["rms"]
    ax.set_title(f"Fig. 6 — desired and printed path (RMS error {rms:.3f} mm)")
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(file, dpi=120)
    plt.close(fig)


def figure_7(run, file):
    """N_d and N component by component over time, and the angle between them (deg)."""
    time = run.log["time"]
    desired = run.figures["desired_normal"]
    measured = run.log["tool_axis"]
    angle = np.degrees(run.figures["angle_error"])
    fig, axes = plt.subplots(4, 1, figsize=(7, 8), sharex=True)
    for i, (ax, name) in enumerate(zip(axes, "xyz")):
        ax.plot(time, desired[:, i], color="tab:blue", label=f"$N_{{d,{name}}}$")
        ax.plot(time, measured[:, i], color="tab:red", linewidth=0.8, label=f"$N_{name}$")
        ax.legend(loc="upper right")
    axes[3].plot(time, angle, color="black", linewidth=0.8)
    axes[3].set_ylabel("angular error (°)")
    axes[3].set_xlabel("time (s)")
    rms = run.summary["angle_error_deg"]["rms"]
    axes[0].set_title(f"Fig. 7 — desired and actual tool orientation (RMS {rms:.3f}°)")
    fig.tight_layout()
    fig.savefig(file, dpi=120)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("figures"))
    parser.add_argument("--small", action="store_true", help="a 4 mm × 3 mm raster (seconds)")
    args = parser.parse_args()
    scenario = {"raster": {"arc_width": 0.003, "axial_length": 0.004}} if args.small else None
    run = ppfc_rs.run_experiment(scenario)
    print(run.table_two)
    args.out.mkdir(parents=True, exist_ok=True)
    figure_6(run, args.out / "fig6_path.png")
    figure_7(run, args.out / "fig7_orientation.png")
    print(f"wrote {args.out / 'fig6_path.png'} and {args.out / 'fig7_orientation.png'}")


if __name__ == "__main__":
    main()
