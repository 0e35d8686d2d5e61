"""The composition point: what builds a run from the settings and the layers below."""
