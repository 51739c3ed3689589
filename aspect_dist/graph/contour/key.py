"""The canonical key of an aspect: equal keys for equal aspects.

The aspect is the labelled planar graph of the drawn contour: cusps, junctions (and one node for a
closed curve without any) joined by the drawn arcs.  Its key is the Weisfeiler–Lehman hash of that
graph (networkx) with the node labels, prefixed by the counts of cusps, junctions, components and
holes.
"""

from __future__ import annotations

import networkx as nx


def aspect_key(vertices: dict, drawn: list, counts: tuple) -> str:
    """Canonical string of the drawn contour graph: ``vertices`` the kinds by id, ``drawn`` the
    drawn arcs as vertex pairs, ``counts`` ``(cusps, junctions, components, holes)``."""
    vertices = dict(vertices)
    G = nx.MultiGraph()
    for u, v in drawn:
        G.add_edge(u, v)
    # vertices of degree 2 that are no junction (joints of the trace, crossings with a hidden
    # arc) are contracted; a closed curve left without any vertex keeps one, labelled ``loop``
    for n in [n for n in G.nodes if vertices[n] in ("joint", "crossing")]:
        if G.degree(n) != 2:
            continue
        nbrs = [v for _, v in G.edges(n)]
        if nbrs == [n]:
            vertices[n] = "loop"
            continue
        G.remove_node(n)
        G.add_edge(*nbrs)
    H = nx.Graph()
    for n in G.nodes:
        H.add_node(("v", n), kind=vertices[n])
    for k, (u, v, _) in enumerate(G.edges(keys=True)):
        H.add_node(("e", k), kind="arc")
        H.add_edge(("v", u), ("e", k))
        H.add_edge(("e", k), ("v", v))
    cusps, junctions, components, holes = counts
    digest = nx.weisfeiler_lehman_graph_hash(H, node_attr="kind", iterations=4, digest_size=8)
    return f"{cusps}c{junctions}t{components}i{holes}h-{digest}"
