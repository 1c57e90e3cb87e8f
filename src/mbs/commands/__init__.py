"""The `mbs` subcommands of the workflow (`workflow.py`: pack, run, sweep, status, keys, demo) and
of the post-processing (`post.py`: post, movie, report); each module's register(subparsers) adds
its own (mbs/cli.py)."""
