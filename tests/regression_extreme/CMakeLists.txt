# The extremes suite (label extreme). Filled in by the extremes work.
