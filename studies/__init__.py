"""Studies built on the workflow and the post-processing: each reproduces one paper."""
