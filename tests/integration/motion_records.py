"""Records for the noise-while-moving tests: a real trajectory's ideal IMU plus a
static record's noise, and trajectories with known still periods. Used by
tests/integration/test_motion.py and tests/bench/still_periods_monte_carlo.py."""
import numpy as np

EUROC_HEADER = ("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
                "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]")


def read_euroc_imu(path):
    return np.loadtxt(path, delimiter=",", comments="#", dtype=np.float64, converters={0: lambda s: int(s)})


def write_euroc_imu(path, stamps_ns, values):
    with open(path, "w") as f:
        f.write(EUROC_HEADER + "\n")
        for t, row in zip(stamps_ns, values):
            f.write("%d,%s\n" % (t, ",".join("%.12g" % v for v in row)))


def add_noise(ideal_path, noise_values, out_path, static_out_path):
    """ideal + (noise - its first row), sample by sample, on the ideal record's stamps; also the
    noise alone on the same stamps (the same noise analysed without the motion)."""
    ideal = np.loadtxt(ideal_path, delimiter=",", comments="#")
    stamps = np.loadtxt(ideal_path, delimiter=",", comments="#", usecols=0, dtype=np.int64)
    n = min(len(ideal), len(noise_values))
    noise = noise_values[:n] - noise_values[0]
    write_euroc_imu(out_path, stamps[:n], ideal[:n, 1:7] + noise)
    write_euroc_imu(static_out_path, stamps[:n], noise_values[:n])
    return n


def read_euroc_poses(path):
    """EuRoC ground truth: ns, p xyz, q wxyz (further columns ignored)."""
    stamps = np.loadtxt(path, delimiter=",", comments="#", usecols=0, dtype=np.int64)
    data = np.loadtxt(path, delimiter=",", comments="#", usecols=range(1, 8))
    return stamps, data


def still_periods_trajectory(gt_path, out_path, still_s=600.0, repeats=2, still_step_s=0.05, trim_start_s=3.0):
    """A TUM trajectory: still at the first pose, the trajectory forward, still at its last pose,
    the trajectory backward (so the poses join), `repeats` times. Returns the still intervals
    (start, end) in seconds of the TUM time. The ground truth's first `trim_start_s` are cut:
    V1_02 stands on the ground there (its spline moves by less than the course noise), so
    every remaining trajectory sample truly moves."""
    stamps, poses = read_euroc_poses(gt_path)
    keep = (stamps - stamps[0]) * 1e-9 >= trim_start_s
    stamps, poses = stamps[keep], poses[keep]
    t = (stamps - stamps[0]) * 1e-9
    span = t[-1]
    rows, still = [], []
    now = 0.0

    def hold(pose):
        nonlocal now
        still.append((now, now + still_s))
        for k in range(int(round(still_s / still_step_s))):
            rows.append((now + k * still_step_s, pose))
        now += still_s

    def move(order):
        nonlocal now
        times = t if order > 0 else span - t[::-1]
        for time, pose in zip(times, poses[::order]):
            rows.append((now + time, pose))
        now += span + still_step_s

    for _ in range(repeats):
        hold(poses[0])
        move(1)
        hold(poses[-1])
        move(-1)
    with open(out_path, "w") as f:
        f.write("# timestamp tx ty tz qx qy qz qw (still periods around a EuRoC trajectory)\n")
        last = -1.0
        for time, p in rows:
            if time <= last:
                continue
            last = time
            # EuRoC q is w x y z; TUM wants x y z w.
            f.write("%.6f %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n" % (time, p[0], p[1], p[2], p[4], p[5], p[6], p[3]))
    return still
