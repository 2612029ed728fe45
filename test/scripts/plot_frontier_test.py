#!/usr/bin/python3
"""scripts/plot_frontier --check on small hand-written frontier.csv files: the return threshold,
the metric tolerance, NaN-skipping medians and the lap count of TORCS drives; with --trade-off,
each TORCS speed/comfort target per seed.

  test/scripts/plot_frontier_test.py [--xunit RESULT.xml]

Run by `catkin_make run_tests` (CMakeLists.txt) with --xunit so catkin_test_results counts it.
"""
import csv
import pathlib
import subprocess
import tempfile
import unittest

import xunit_runner  # beside this file

REPO = pathlib.Path(__file__).resolve().parents[2]
PLOT_FRONTIER = REPO / "scripts/plot_frontier"
TORCS_ARGS = ["--metric", "speed:higher", "--metric", "sm:lower", "--frontier", "speed:sm"]
NAN = float("nan")


def torcs_row(method, seed, alpha, ret, speed, sm, lap_time):
    return {"method": method, "variant": "torcs", "seed": seed, "alpha": alpha, "threshold": alpha * 140000,
            "eval_return": ret, "eval_speed": speed, "eval_sm": sm, "eval_lap_time": lap_time}


def lapping(method, seed, alpha, speed=34.0, sm=0.2, ret=130000):
    return torcs_row(method, seed, alpha, ret, speed, sm, 60.0)


def off_track(method, seed, alpha, ret=43000):
    # What torcs_frontier writes for a drive that leaves the track: only the return is kept.
    return torcs_row(method, seed, alpha, ret, NAN, NAN, NAN)


def drive(method, seed, alpha, ret, speed, dsteer, sm, lap_time=58.0, r_base=129900, r_max=138000):
    return {"method": method, "variant": "torcs", "seed": seed, "alpha": alpha,
            "threshold": r_base + alpha * (r_max - r_base), "eval_return": ret, "eval_speed": speed,
            "eval_mean_abs_dsteer": dsteer, "eval_sm": sm, "eval_lap_time": lap_time}


def trade_off_rows(seed=1, speeds=(34.5, 35.0, 35.6, 36.5, 37.5, 38.5), sms=(0.11, 0.13, 0.16, 0.2, 0.25, 0.3)):
    alphas = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)
    rows = [drive("rcbc_conditioned", seed, a, 130000 + 8500 * a, v, 0.004 + 0.004 * a, sm)
            for a, v, sm in zip(alphas, speeds, sms)]
    return rows + [drive("ppo", seed, 1.0, 143000, 39.0, 0.04, 1.3, 53.0),
                   drive("expert", 0, 0.0, 129862, 34.37, 0.0039, 0.08, 59.9)]


class PlotFrontierCheck(unittest.TestCase):
    def check(self, rows, args):
        """(exit status, output) of plot_frontier --check on rows written to a fresh frontier.csv."""
        with tempfile.TemporaryDirectory() as d:
            with open(pathlib.Path(d) / "frontier.csv", "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(rows[0]))
                w.writeheader()
                w.writerows(rows)
            # plot_frontier's own interpreter (/usr/bin/python3, where Debian's matplotlib is).
            p = subprocess.run([str(PLOT_FRONTIER), d, *args, "--check"], capture_output=True, text=True)
            self.assertTrue((pathlib.Path(d) / "frontier.png").exists(), p.stdout + p.stderr)
            return p.returncode, p.stdout + p.stderr

    def test_holds_when_every_target_is_met(self):
        rows = []
        for seed in (1, 2, 3):
            for a in (0.2, 0.6):
                rows += [lapping("rcbc_conditioned", seed, a, speed=34.0 + seed, sm=0.19),
                         lapping(f"rcbc_a{a}", seed, a, speed=33.5 + seed, sm=0.2)]
        rc, out = self.check(rows, TORCS_ARGS)
        self.assertEqual(rc, 0, out)
        self.assertIn("laps conditioned | laps fixed", out)
        self.assertIn("| 3/3 | 3/3 |", out)

    def test_return_under_the_threshold_fails(self):
        rows = [lapping("rcbc_conditioned", 1, 0.2), lapping("rcbc_conditioned", 1, 1.0, ret=131000),
                lapping("rcbc_a0.2", 1, 0.2), lapping("rcbc_a1.0", 1, 1.0, ret=120000)]
        rc, out = self.check(rows, TORCS_ARGS)
        self.assertEqual(rc, 1, out)
        self.assertIn("alpha 1: conditioned return 131000.0 < threshold 140000.0", out)

    def test_a_metric_outside_the_tolerance_fails(self):
        rows = [lapping("rcbc_conditioned", 1, 0.2, sm=0.23), lapping("rcbc_conditioned", 1, 0.6),
                lapping("rcbc_a0.2", 1, 0.2, sm=0.2), lapping("rcbc_a0.6", 1, 0.6)]
        rc, out = self.check(rows, TORCS_ARGS)
        self.assertEqual(rc, 1, out)
        self.assertIn("alpha 0.2: sm 0.23 (conditioned) vs 0.2 (fixed rcbc_a0.2), +15 %", out)

    def test_fewer_laps_than_the_fixed_policy_fails(self):
        rows = []
        for seed in (1, 2, 3):
            rows.append(lapping("rcbc_a0.2", seed, 0.2))
            rows.append(lapping("rcbc_a0.6", seed, 0.6))
            rows.append(lapping("rcbc_conditioned", seed, 0.6))
            rows.append(lapping("rcbc_conditioned", seed, 0.2) if seed == 1 else off_track("rcbc_conditioned", seed, 0.2))
        rc, out = self.check(rows, TORCS_ARGS)
        self.assertEqual(rc, 1, out)
        self.assertIn("alpha 0.2: the conditioned policy laps on 1/3 seeds, the fixed one (rcbc_a0.2) on 3/3", out)
        self.assertNotIn("alpha 0.6: the conditioned", out)

    def test_medians_skip_the_drives_that_left_the_track(self):
        # The conditioned policy laps on 2 of 3 seeds, the fixed one on 1: the speed is compared
        # over the lapping drives (34 and 36 -> 35 against 34.5), not over a NaN.
        rows = [lapping("rcbc_conditioned", 1, 0.8, speed=34.0), lapping("rcbc_conditioned", 2, 0.8, speed=36.0),
                off_track("rcbc_conditioned", 3, 0.8), lapping("rcbc_a0.8", 1, 0.8, speed=34.5),
                off_track("rcbc_a0.8", 2, 0.8), off_track("rcbc_a0.8", 3, 0.8),
                lapping("rcbc_conditioned", 1, 0.2), lapping("rcbc_a0.2", 1, 0.2)]
        rc, out = self.check(rows, TORCS_ARGS)
        self.assertEqual(rc, 0, out)
        self.assertIn("| 0.8 | 112000 | 130000.0 | 43000.0 | 2/3 | 1/3 | 35 | 34.5 |", out)

    def test_a_fixed_policy_that_never_laps_is_not_compared(self):
        rows = [lapping("rcbc_conditioned", 1, 0.8), off_track("rcbc_a0.8", 1, 0.8),
                lapping("rcbc_conditioned", 1, 0.2), lapping("rcbc_a0.2", 1, 0.2)]
        rc, out = self.check(rows, TORCS_ARGS)
        self.assertEqual(rc, 0, out)
        self.assertIn("note: alpha 0.8: speed not compared: the fixed policy (rcbc_a0.8) completed no lap", out)

    def test_rows_without_lap_times_have_no_lap_check(self):
        # rcbc_experiment's layout (InvertedPendulum): no eval_lap_time column.
        rows = [{"method": m, "variant": "clean", "seed": 1, "alpha": a, "threshold": a * 1000, "eval_return": 1000,
                 "eval_distance_to_target": d} for m, a, d in
                [("rcbc_conditioned", 0.2, 0.019), ("rcbc_conditioned", 1.0, 0.02), ("rcbc_a0.2", 0.2, 0.0195),
                 ("rcbc_a1.0", 1.0, 0.11)]]
        rc, out = self.check(rows, ["--metric", "distance_to_target:lower"])
        self.assertEqual(rc, 0, out)
        self.assertNotIn("laps", out)

    # --trade-off: the TORCS speed/comfort targets of one conditioned policy, per seed.

    def test_trade_off_holds_when_every_target_is_met(self):
        rc, out = self.check(trade_off_rows(1) + trade_off_rows(2)[:-1], ["--trade-off"])
        self.assertEqual(rc, 0, out)
        self.assertIn("### Seed 2", out)
        self.assertIn("holds: every target", out)

    def test_trade_off_each_target_fails_on_its_own(self):
        cases = {
            "speed falls by 0.40 m/s from alpha 0.2 to 0.4": dict(speeds=(34.5, 35.0, 34.6, 36.5, 37.5, 38.5)),
            "Sm falls by 19 % from alpha 0.4 to 0.6": dict(sms=(0.11, 0.13, 0.16, 0.13, 0.25, 0.3)),
            "the speed end is +8.7 % faster than the comfort end": dict(speeds=(34.5, 35.0, 35.6, 36.5, 37.4, 37.5)),
            "the comfort end's Sm 0.180 is 2.25x the demonstration's": dict(sms=(0.18, 0.19, 0.2, 0.22, 0.25, 0.3)),
            "the speed end keeps 94.9 % of PPO's speed": dict(speeds=(34.0, 35.0, 35.6, 36.5, 37.0, 37.0)),
        }
        for message, kwargs in cases.items():
            with self.subTest(message):
                rc, out = self.check(trade_off_rows(3, **kwargs), ["--trade-off"])
                self.assertEqual(rc, 1, out)
                self.assertIn("seed 3: " + message, out)

    def test_trade_off_return_under_r_hat_and_a_drive_off_the_track_fail(self):
        rows = trade_off_rows(1)
        rows[2]["eval_return"] = 131000  # R_hat at 0.4 is 133140
        rows[4]["eval_lap_time"] = NAN
        rc, out = self.check(rows, ["--trade-off"])
        self.assertEqual(rc, 1, out)
        self.assertIn("seed 1: alpha 0.4: return 131000 < R_hat 133140", out)
        self.assertIn("seed 1: alpha 0.8 leaves the track", out)

    def test_trade_off_ppo_not_lapping_or_too_smooth_for_the_ratio_fails(self):
        rows = trade_off_rows(1)
        rows[-2]["eval_lap_time"] = NAN
        rc, out = self.check(rows, ["--trade-off"])
        self.assertIn("seed 1: PPO does not complete the lap", out)
        rows = trade_off_rows(1)
        rows[-2]["eval_sm"] = 0.8  # 2.7x the speed end's 0.3
        rc, out = self.check(rows, ["--trade-off"])
        self.assertEqual(rc, 1, out)
        self.assertIn("seed 1: the speed end is 2.7x smoother than PPO by Sm", out)


if __name__ == "__main__":
    xunit_runner.main(PlotFrontierCheck, "plot_frontier_test")
