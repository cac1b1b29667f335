"""Why the floating 500 kg/m³ square of :mod:`floe.falling` turned so slowly towards 45° (issue 5):
the hydraulic torque on the square held half submerged (centre at the water level, the water
cut out round it) in the falling-solids column, against the hydrostatic torque of the flat
water level, ``ρ g ∫ (x − x_c) dA`` over the area below it.

The torque on the square is by default that of the pressures the water reads at its elements
(``body_torque="pressure"``, see :class:`floe.Scene`); ``--body-torque loads`` takes that of its
element loads instead, which cancelled the righting moment. Either way the script also prints
the element loads' torque split into their normal and along-face parts (the renormalisation's
excess charged to the elements has a part along the face).

``fixed ANGLE``: held at ANGLE [deg] from the start; prints the torque and vertical force over
the second half of the run next to the hydrostatic ones, and the element loads' torque.
``turn FROM TO``: turned at a constant rate from FROM to TO over ``--turn-time`` seconds, then
held; prints the torque per 0.1 s, so that the jump when it stops reads the damping (the
torque of the motion) and the drift after it the memory of the water next to it.
``dropped``: the falling-solids case itself (released 5 cm above the water, tilted 10°);
prints per 0.5 s the angle, the torque and the element loads' next to the hydrostatic torque
of the flat water level at the square's angle. ``mirror ANGLE``: lists the particles the
cut-out keeps that have no mirror image about the square's vertical axis (at 45° the square
and the lattice are both mirror-symmetric, and so should be what the cut-out keeps).

    python benchmarks/square_torque.py fixed 40 --duration 1.5
    python benchmarks/square_torque.py turn 30 36 --turn-time 0.6 --duration 1.2
    python benchmarks/square_torque.py dropped --duration 6 [--body-torque loads]
    python benchmarks/square_torque.py mirror 45
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import floe
from floe import falling

RHO, G = 1000.0, 9.81


def scene_with_square(angle: float, dx: float, trajectory=None, **options):
    """The falling-solids column with the square held at `angle` [rad], centre at the water
    level (or moved along `trajectory`); returns the simulation and the square's index."""
    scene = floe.Scene(2, dx, threads=1, periodic={"x": (0.0, falling.WIDTH)}, **options)
    scene.add_polyline_wall([[0.0, 0.0], [falling.WIDTH, 0.0]], name="floor")
    scene.fill_box([0.0, 0.0], [falling.WIDTH, falling.DEPTH])
    centre = [0.5 * falling.WIDTH, falling.DEPTH]
    motion = {"motion": "fixed"} if trajectory is None else {"trajectory": trajectory}
    square = scene.add_box([0.5 * falling.SIZE] * 2, centre, density=500.0, rotation=angle, **motion)
    return scene.build(), square


def hydrostatic(centre, angle: float, level: float) -> tuple[float, float]:
    """Torque about `centre` and vertical force of still water at `level` on the square."""
    below = falling.clip_below(falling.corners(centre, angle), level)
    x, z = below.T
    cross = x * np.roll(z, -1) - np.roll(x, -1) * z
    area = 0.5 * cross.sum()
    moment = ((x + np.roll(x, -1)) * cross).sum() / 6.0
    return RHO * G * (moment - centre[0] * area), RHO * G * area


def torque_parts(sim, square) -> tuple[float, float]:
    """Torques about the square's centre of the normal and of the along-face parts of its
    element loads (:meth:`floe.Simulation.element_forces`) in the current state."""
    elements = sim.body_elements(square)
    lever = np.asarray(sim.element_positions)[elements] - sim.bodies["com"][square]
    normal = np.asarray(sim.element_normals)[elements]
    force = np.asarray(sim.element_forces())[elements]
    normal_part = (force * normal).sum(axis=1)[:, None] * normal
    parts = (normal_part, force - normal_part)
    return tuple(float((lever[:, 0] * f[:, 1] - lever[:, 1] * f[:, 0]).sum()) for f in parts)


def record_loads(sim, square, duration: float):
    """(time, angle [deg], torque, vertical force, normal and along-face torques) every 5 ms,
    in the state at the output."""
    rows = []

    def record(s):
        force, torque = s.body_loads()
        angle = math.degrees(float(s.bodies["rotation"][square]))
        rows.append((s.time, angle, torque[square], force[square][1], *torque_parts(s, square)))

    sim.run(duration, output_interval=0.005, callback=record)
    return np.array(rows)


def options(args) -> dict:
    """The scene options the command line sets."""
    return {"wall_fill": args.wall_fill, "body_torque": args.body_torque}


def fixed(args) -> None:
    angle = math.radians(args.angles[0])
    sim, square = scene_with_square(angle, args.dx, **options(args))
    centre = sim.bodies["com"][square]
    rows = record_loads(sim, square, args.duration)
    late = rows[:, 0] > 0.5 * args.duration
    _, level = falling.submerged_fraction(float(sim.weights.sum()), centre, angle)
    torque, lift = hydrostatic(centre, angle, level)
    print(f"fixed {args.angles[0]:g}°: torque {rows[late, 2].mean():+.4f} N·m/m (hydrostatic {torque:+.4f}), "
          f"vertical force {rows[late, 3].mean():.3f} N/m (hydrostatic {lift:.3f}) over "
          f"{0.5 * args.duration:g}–{args.duration:g} s; the element loads' normal parts give "
          f"{rows[late, 4].mean():+.4f}, their along-face parts {rows[late, 5].mean():+.4f}")


def turn(args) -> None:
    if len(args.angles) < 2:
        raise SystemExit("turn needs two angles: FROM TO [deg]")
    start, end = (math.radians(a) for a in args.angles[:2])
    times = np.linspace(0.0, args.turn_time, 50)[1:]
    centre = [0.5 * falling.WIDTH, falling.DEPTH]
    rotations = [start + (end - start) * t / args.turn_time for t in times] + [end]
    trajectory = (list(times) + [args.duration + 1.0], [centre] * (len(times) + 1), rotations)
    sim, square = scene_with_square(start, args.dx, trajectory, **options(args))
    rows = record_loads(sim, square, args.duration)
    for t0 in np.arange(0.0, args.duration - 1e-9, 0.1):
        window = (rows[:, 0] > t0) & (rows[:, 0] <= t0 + 0.1)
        angle, torque = rows[window, 1].mean(), rows[window, 2].mean()
        print(f"{t0:.1f}–{t0 + 0.1:.1f} s: angle {angle:.2f}°, torque {torque:+.4f} N·m/m")


def dropped(args) -> None:
    scene, square = falling.falling_scene(500.0, args.dx, threads=1, **options(args))
    sim = scene.build()
    rows = []

    def record(s):
        centre, angle = s.bodies["com"][square], float(s.bodies["rotation"][square])
        _, level = falling.submerged_fraction(float(s.weights.sum()), centre, angle)
        rows.append((s.time, math.degrees(angle) % 90.0, s.body_loads()[1][square], *torque_parts(s, square),
                     hydrostatic(centre, angle, level)[0]))

    sim.run(args.duration, output_interval=0.01, callback=record)
    rows = np.array(rows)
    for t0 in np.arange(0.0, args.duration - 1e-9, 0.5):
        m = rows[(rows[:, 0] > t0) & (rows[:, 0] <= t0 + 0.5)].mean(axis=0)
        print(f"{t0:.1f}–{t0 + 0.5:.1f} s: angle {m[1]:.2f}°, torque {m[2]:+.4f} N·m/m "
              f"(element loads: normal parts {m[3]:+.4f}, along-face parts {m[4]:+.4f}), "
              f"hydrostatic {m[5]:+.4f}")


def mirror(args) -> None:
    sim, _ = scene_with_square(math.radians(args.angles[0]), args.dx)
    x = sim.positions
    image = x.copy()
    image[:, 0] = falling.WIDTH - image[:, 0]
    gap = np.array([np.linalg.norm(x - p, axis=1).min() for p in image])
    lonely = np.flatnonzero(gap > 1e-9)
    print(f"mirror {args.angles[0]:g}°: {len(lonely)} of {len(x)} particles without a mirror image")
    for i in lonely:
        print(f"  x = {x[i, 0]:.5f}, z = {x[i, 1]:.5f} (nearest image {gap[i]:.2e} m away)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("case", choices=["fixed", "turn", "dropped", "mirror"])
    parser.add_argument("angles", type=float, nargs="*", help="angle(s) [deg]")
    parser.add_argument("--dx", type=float, default=0.01)
    parser.add_argument("--duration", type=float, default=1.2)
    parser.add_argument("--turn-time", type=float, default=0.6)
    parser.add_argument("--wall-fill", type=float, default=0.0, help="hole filling F")
    parser.add_argument("--body-torque", choices=["pressure", "loads"], default="pressure")
    args = parser.parse_args()
    if args.case != "dropped" and not args.angles:
        parser.error(f"{args.case} needs an angle [deg]")
    {"fixed": fixed, "turn": turn, "dropped": dropped, "mirror": mirror}[args.case](args)


if __name__ == "__main__":
    main()
