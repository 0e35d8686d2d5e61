"""What the study reports: summary metrics, claims, decomposition, robustness, maps."""
