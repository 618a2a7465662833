// Placeholder translation unit; the module lands in its own change.
