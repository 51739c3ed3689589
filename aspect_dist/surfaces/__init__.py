"""The observed surfaces: implicit (App. B), parametric patches and closed rational surfaces
(App. A), exact ray casting along their lines, and the built-in examples.  Below the events:
a surface knows its own geometry, not the events traced on it."""
