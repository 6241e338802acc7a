"""The lab's scheduling: glyphs and their layout, the plan of moves, proximity detection and the scheduler."""
