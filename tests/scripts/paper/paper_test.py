#!/usr/bin/env python3
"""Unit tests of scripts/paper/paper.py: how result rows are given their plot series."""
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "..", "scripts", "paper"))
import paper  # noqa: E402


def candidates(*samplers):
    """The candidate list collect() builds from spec samplers."""
    return [paper.series_candidate(s) for s in samplers]


class SeriesForTest(unittest.TestCase):
    def test_settings_parts_name_the_run_suffix(self):
        self.assertEqual(paper.settings_parts({"name": "selfgad", "beta": 250, "guidance_init": "noise"}),
                         ["_gi-noise"])
        self.assertEqual(paper.settings_parts({"name": "selfgad", "squared_norm": True}), ["_sn-1"])

    def test_plain_sampler_does_not_claim_a_run_with_settings(self):
        c = candidates({"name": "selfgad", "beta": "@best", "series": "plain"},
                       {"name": "selfgad", "beta": "@best", "guidance_init": "noise", "series": "noise"})
        self.assertEqual(paper.series_for(c, "selfgad_n1_b250_h1_d0", "selfgad", 250), "plain")
        self.assertEqual(paper.series_for(c, "selfgad_n1_b250_h1_d0_gi-noise", "selfgad", 250), "noise")

    def test_numeric_beta_separates_series_with_the_same_settings(self):
        c = candidates({"name": "selfgad", "beta": "@best", "guidance_init": "noise", "series": "best"},
                       {"name": "selfgad", "beta": 62.5, "guidance_init": "noise", "series": "G = 62.5"})
        self.assertEqual(paper.series_for(c, "selfgad_n1_b62p5_h1_d0_gi-noise", "selfgad", 62.5), "G = 62.5")
        self.assertEqual(paper.series_for(c, "selfgad_n1_b250_h1_d0_gi-noise", "selfgad", 250), "best")

    def test_a_run_no_spec_sampler_matches_gets_the_default(self):
        c = candidates({"name": "selfgad", "beta": 500, "series": "sweep"})
        self.assertEqual(paper.series_for(c, "selfgad_n1_b1000_h1_d0", "selfgad", 1000), "selfgad")
        self.assertEqual(paper.series_for(c, "selfgad_n1_b500_h1_d0", "selfgad", 500), "sweep")

    def test_parts_match_whole_settings_only(self):
        c = candidates({"name": "selfgad", "beta": 250, "beta_rule": "motion", "series": "floor"},
                       {"name": "selfgad", "beta": 250, "beta_rule": "motion_mean", "series": "mean"},
                       {"name": "selfgad", "beta": 250, "series": "fixed"})
        self.assertEqual(paper.series_for(c, "selfgad_n1_b250_h1_d1_br-motion", "selfgad", 250), "floor")
        self.assertEqual(paper.series_for(c, "selfgad_n1_b250_h1_d1_br-motionxmean", "selfgad", 250), "mean")
        self.assertEqual(paper.series_for(c, "selfgad_n1_b250_h1_d1", "selfgad", 250), "fixed")


def row(group, series, beta, scores):
    return {"group": group, "series": series, "beta": beta, "run": "%s_%s_%g" % (group, series, beta),
            "scores": dict(enumerate(scores))}


class AdaptiveClaimTest(unittest.TestCase):
    CLAIM = {"kind": "adaptive", "text": "t", "paper": "p", "series": "ad", "fixed_series": "fx",
             "groups": ["d0", "d1"]}

    def fixed(self):
        # Best fixed: G 1 at d0 (0.9), G 2 at d1 (0.8); best single G: 1 (mean 0.75 vs 0.7).
        return [row("d0", "fx", 1, [0.9, 0.9, 0.9]), row("d0", "fx", 2, [0.6, 0.6, 0.6]),
                row("d1", "fx", 1, [0.6, 0.6, 0.6]), row("d1", "fx", 2, [0.8, 0.8, 0.8])]

    def test_met_and_beats_when_the_rule_matches_each_best(self):
        rows = self.fixed() + [row("d0", "ad", 1, [0.91, 0.911, 0.91]), row("d1", "ad", 1, [0.81, 0.81, 0.811])]
        text = paper.adaptive_claim(rows, self.CLAIM)
        self.assertIn("d0: 0.910 vs G 1 0.900", text)
        self.assertIn("d1: 0.810 vs G 2 0.800", text)
        self.assertIn("best single G 1 0.750", text)
        self.assertIn("met at 95% at every drift", text)
        self.assertIn("beats the best single G (difference > 0 at 95%)", text)

    def test_not_met_when_far_below_one_best(self):
        rows = self.fixed() + [row("d0", "ad", 1, [0.9, 0.9, 0.9]), row("d1", "ad", 1, [0.6, 0.61, 0.6])]
        text = paper.adaptive_claim(rows, self.CLAIM)
        self.assertIn("not met: below the best fixed G", text)

    def test_pending_without_every_group(self):
        rows = self.fixed() + [row("d0", "ad", 1, [0.9, 0.9, 0.9])]
        self.assertIn("pending", paper.adaptive_claim(rows, self.CLAIM))


class PlotTest(unittest.TestCase):
    def test_categories_follow_the_spec_not_the_alphabet(self):
        import tempfile
        spec = {"title": "t", "plot": {"x": "x", "xlabel": "x", "ylabel": "y"},
                "groups": [{"name": g, "x": g, "samplers": [{"name": "random"}]}
                           for g in ("low", "medium", "high")]}
        # Rows arrive in the run directories' (alphabetical) order.
        rows = [{"x": g, "series": "random", "scores": {1: 0.5}, "successes": {1: True}}
                for g in ("high", "low", "medium")]
        with tempfile.TemporaryDirectory() as d:
            paper.plot("figx", spec, d, rows)
            with open(os.path.join(d, "figx.gp")) as f:
                gp = f.read()
        self.assertIn('set xtics ("low" 0, "medium" 1, "high" 2)', gp)


if __name__ == "__main__":
    unittest.main()
