"""Analysis of gaits built on runs and batches: the return map and its fixed points
(`periodic`), the stride map (`stride_map`), validation against analytic results
(`validate`), the search for the paper's unspecified parameters (`gait_search`) and how
well a controller dates its touchdowns (`touchdown`)."""
