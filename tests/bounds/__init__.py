"""Soundness tests of the Lemma's constants and inequalities (MATH.md sections 2, 3 and 7)."""
