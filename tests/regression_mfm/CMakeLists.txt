# MFM regressions (numerics.md 8.1-8.3 with MFM; docs/validation.md). Filled in by the MFM regression work.
