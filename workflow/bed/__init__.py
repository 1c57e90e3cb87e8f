"""A bed before it settles: the box and what a bed costs (box), the random placement of its
grains (placement), the check that a packed bed holds a config's grains (check)."""
