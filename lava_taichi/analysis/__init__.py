"""What a run did, read from its snapshot datasets (never from solver objects): Huppert's
gravity currents and the dam-break errors, slices and the carapace of a dome."""
