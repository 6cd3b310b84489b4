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


if __name__ == "__main__":
    unittest.main()
