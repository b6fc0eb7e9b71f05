"""Touch-down bearing kinds beyond the lumped ring: each module holds what is its own (the keys
it refuses or adds, how it changes a station's kernel row, its outputs and their names)."""
