"""Pictures of the results: shaded ray casts of the object, maps of the view sphere, the figures
(the paper's Fig. 4 and 5) and the self-contained viewer page with its assets."""
