"""Analysis of gaits built on runs and batches: the return map and its fixed points
(`periodic`), the stride map (`stride_map`), validation against analytic results
(`validate`) and the search for the paper's unspecified parameters (`gait_search`)."""
