"""The degree-of-freedom layout: where the nodes and the unknowns sit, and which unknowns
each equation reads (the one sparsity pattern and its bands).

Nodes sit on every layer interface; each node's control volume is made of
half-elements that may belong to two layers, so the grid is described by its
*layer-node entries*: every (layer, node) pair, an interface node appearing twice.

Unknowns, interleaved node by node so that the Jacobian is banded:

* ``DofLayout.content`` — per node, θ: the liquid of its control volume
  (pores and fibers) divided by its capacity [-];
* ``DofLayout.fiber`` — per fiber entry (a layer-node entry of a layer with
  fibers), the fiber unknown (S_f, or S_f² for the exact form), right after its
  node's θ;
* ``DofLayout.absorbed`` — per wettable face, ``A'_f``: the liquid that has
  crossed from the face node into the interior [normalised by the domain's
  capacity], first (bottom) or last (top).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy import sparse

from .mesh import Mesh
from .stack import LayerStack

__all__ = ["DofLayout", "JacobianStructure", "as_slice"]


class JacobianStructure(NamedTuple):
    """The coalesced entries of the Jacobian for one set of held faces."""

    rows: np.ndarray     # row of each entry, sorted by (row, col)
    cols: np.ndarray     # its column
    keep: np.ndarray     # which entries of :meth:`DofLayout.jacobian_blocks` survive
    inverse: np.ndarray  # the coalesced entry each surviving (and each held) entry adds to
    flat: np.ndarray     # row · n_unknowns + col of each entry (sorted)


class DofLayout:
    """Nodes, layer-node entries, faces and the numbering of the unknowns of one layer
    stack on one mesh.

    Parameters
    ----------
    stack : LayerStack
        Layers of the solved domain.
    mesh : Mesh
        Node placement.
    wettable_faces : tuple of {"bottom", "top"}
        Domain faces that may be held at p_c = 0 (each gets an absorbed-volume
        unknown). The mid-plane of a mirrored half is never wettable.
    domain : {"sheet", "strip"}
        What the solved domain is, for messages (:meth:`where`): through a sheet z in
        µm, along a wicking strip x in mm.
    """

    def __init__(self, stack: LayerStack, mesh: Mesh, wettable_faces=("bottom", "top"),
                 domain: str = "sheet"):
        if domain not in ("sheet", "strip"):
            raise ValueError(f"domain = {domain!r} must be 'sheet' or 'strip'")
        self.domain = domain
        layers = stack.layers
        self._place_nodes(layers, mesh)
        self._assign_owners(layers)
        self._place_fibers(layers)
        # faces
        self.faces = ("bottom",) + (() if stack.mirrored else ("top",))
        self.wettable = tuple(f for f in self.faces if f in wettable_faces)
        self.face_node = {"bottom": 0, "top": self.n_nodes - 1}
        self._number_unknowns()
        # the same index sets as slices where they are strided (a slice indexes in
        # ~0.2 µs, an index array in ~1.5 µs)
        self.content_slice, self.fiber_slice, self.fiber_node_slice, self.fiber_ln_slice = (
            as_slice(a) for a in (self.content, self.fiber, self.fiber_node, self.fiber_ln))
        self.pattern = self._sparsity()
        rows, cols = self.pattern.nonzero()
        self.lband = int(max(0, (rows - cols).max()))
        self.uband = int(max(0, (cols - rows).max()))

    def _place_nodes(self, layers, mesh: Mesh) -> None:
        """Node positions, and the layer-node entries with their half-cell volumes."""
        local = mesh.layer_nodes([layer.thickness for layer in layers])
        z_nodes, ln_node, ln_layer, ln_vol = [], [], [], []
        start = 0
        spans = []
        for j, (layer, zl) in enumerate(zip(layers, local, strict=False)):
            z = layer.z_bottom + zl
            if j > 0:
                z[0] = z_nodes[-1][-1]  # the shared interface node, bit for bit
            n = len(z)
            vol = np.zeros(n)
            dz = np.diff(z)
            vol[:-1] += 0.5 * dz
            vol[1:] += 0.5 * dz
            ln_node.append(np.arange(start, start + n))
            ln_layer.append(np.full(n, j))
            ln_vol.append(vol)
            spans.append((start, start + n))
            z_nodes.append(z if j == 0 else z[1:])
            start += n - 1
        #: node positions from the bottom face of the solved domain [m]
        self.z = np.concatenate(z_nodes)
        self.n_nodes = len(self.z)
        #: (first node, one past the last node) of each layer
        self.layer_spans = spans
        self.ln_node = np.concatenate(ln_node)     # node of each layer-node entry
        self.ln_layer = np.concatenate(ln_layer)   # its layer
        self.ln_vol = np.concatenate(ln_vol)       # its half-cell volume per area [m]
        self.ln_z = self.z[self.ln_node]

    def _assign_owners(self, layers) -> None:
        """The owner of each node (the adjacent layer that empties last: largest pc_max),
        the capacities, and the interface nodes."""
        n_nodes = self.n_nodes
        pcmax = np.array([layer.retention.law.pc_max for layer in layers])
        owner = np.full(n_nodes, -1)
        for j, (a, b) in enumerate(self.layer_spans):
            nodes = np.arange(a, b)
            take = (owner[nodes] < 0) | (pcmax[j] > pcmax[owner[nodes]])
            owner[nodes[take]] = j
        self.owner = owner
        self.ln_owned = owner[self.ln_node] == self.ln_layer
        porosity = np.array([layer.medium.porosity for layer in layers])
        fiber_frac = np.array([layer.medium.fiber_volume_fraction for layer in layers])
        self.ln_porosity = porosity[self.ln_layer]
        #: liquid per area a control volume holds when full [m]
        self.capacity = np.bincount(
            self.ln_node, self.ln_vol * (porosity + fiber_frac)[self.ln_layer], n_nodes)
        self.volume_scale = float(self.capacity.sum())
        #: pore volume per area of each node's owning layer [m]
        self.own_pore_volume = np.bincount(
            self.ln_node, self.ln_vol * self.ln_porosity * self.ln_owned, n_nodes)
        #: interface node → (its owner's layer-node entry, the other layer's entry)
        self.interfaces = {}
        for i in np.flatnonzero(np.bincount(self.ln_node, minlength=n_nodes) > 1):
            entries = np.flatnonzero(self.ln_node == i)
            self.interfaces[int(i)] = (int(entries[self.ln_owned[entries]][0]),
                                       int(entries[~self.ln_owned[entries]][0]))

    def _place_fibers(self, layers) -> None:
        """One fiber entry per layer-node entry of a layer with fibers."""
        has_f = np.array([layer.has_fibers for layer in layers])
        fib = np.flatnonzero(has_f[self.ln_layer])
        self.fiber_ln = fib                         # layer-node entry of each fiber entry
        self.fiber_node = self.ln_node[fib]         # its node
        if len(np.unique(self.fiber_node)) != len(fib):
            raise ValueError("two fibrous layers share a node; not supported")
        if len(set(self.ln_layer[fib].tolist())) > 1:
            raise ValueError("more than one fibrous layer; not supported")
        #: fiber liquid per area of each fiber entry at S_f = 1 [m]
        self.fiber_content_coef = np.array(
            [layers[j].medium.fiber_volume_fraction for j in self.ln_layer[fib]]) * self.ln_vol[fib]
        self.fiber_of_node = np.full(self.n_nodes, -1)   # fiber entry of a node, −1 if none
        self.fiber_of_node[self.fiber_node] = np.arange(len(self.fiber_node))

    def _number_unknowns(self) -> None:
        """The index sets: θ per node, the fiber unknown after it, ``A'_f`` at the ends."""
        k = 1 if "bottom" in self.wettable else 0
        content = np.empty(self.n_nodes, int)
        fiber = np.full(self.n_nodes, -1)
        for i in range(self.n_nodes):
            content[i] = k
            k += 1
            if self.fiber_of_node[i] >= 0:
                fiber[i] = k
                k += 1
        #: wettable face → index of its absorbed volume ``A'_f``
        self.absorbed = {}
        if "bottom" in self.wettable:
            self.absorbed["bottom"] = 0
        if "top" in self.wettable:
            self.absorbed["top"] = k
            k += 1
        self.n_unknowns = k
        #: index of θ of each node
        self.content = content
        #: index of the fiber unknown of each fiber entry (ordered like ``fiber_ln``)
        self.fiber = fiber[self.fiber_node]
        #: node whose θ an unknown is, or −1
        self.node_of_content = np.full(k, -1)
        self.node_of_content[content] = np.arange(self.n_nodes)

    def where(self, position: float) -> str:
        """A position [m] as messages name it: ``"z = 5.9 µm"`` through a sheet,
        ``"x = 12.3 mm"`` along a strip (from its wetted end)."""
        if self.domain == "strip":
            return f"x = {position * 1e3:.4g} mm"
        return f"z = {position * 1e6:.4g} µm"

    def describe_unknown(self, i: int, layers) -> str:
        """Which unknown index ``i`` is and where it sits: its kind, node, z (from the
        bottom face of the solved domain) and layer (both at an interface, the owner
        first; ``layers``: the stack's layers, for their names)."""
        if i in self.absorbed.values():
            face = next(f for f, ia in self.absorbed.items() if ia == i)
            return f"absorbed volume of the {face} face"
        nodes = np.flatnonzero(self.content == i)
        if len(nodes):
            node, kind = int(nodes[0]), "θ (liquid content)"
        else:
            node, kind = int(self.fiber_node[np.flatnonzero(self.fiber == i)[0]]), "fiber state"
        names = [f"{'strip' if self.domain == 'strip' else layers[j].role} "
                 f"{layers[j].medium.name}"
                 for j in dict.fromkeys([int(self.owner[node]),
                                         *self.ln_layer[self.ln_node == node].tolist()])]
        where = "interface " + " | ".join(names) if len(names) > 1 else names[0]
        return f"{kind} at node {node} ({self.where(self.z[node])}, {where})"

    # -- the structure of the Jacobian ---------------------------------------------------------
    def face_neighbour(self, f: str) -> int:
        """The node next to face ``f``'s node."""
        return self.face_node[f] + 1 if f == "bottom" else self.face_node[f] - 1

    def coupled_nodes(self):
        """(balance-row nodes i, nodes j whose unknowns enter row i, whether j has fibers):
        the left neighbour, the right neighbour and the node itself."""
        n = self.n_nodes
        for i_row, j_node in ((np.arange(1, n), np.arange(n - 1)),
                              (np.arange(n - 1), np.arange(1, n)),
                              (np.arange(n), np.arange(n))):
            yield i_row, j_node, self.fiber_of_node[j_node] >= 0

    def jacobian_blocks(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """(rows, cols) of the Jacobian's entries, block by block, whichever faces are
        held: the order in which the DAE computes their values.

        θ̇ of every node; each balance row's θ and fiber unknowns of the node and its two
        neighbours; each fiber row's own unknown and its node's θ; each absorbed-volume
        row's own unknown and the unknowns of the face node and its neighbour (the face
        element's flux).
        """
        content, fiber, fib_of = self.content, self.fiber, self.fiber_of_node
        blocks = [(content, content)]
        for i_row, j_node, has in self.coupled_nodes():
            blocks += [(content[i_row], content[j_node]),
                       (content[i_row[has]], fiber[fib_of[j_node[has]]])]
        blocks += [(fiber, fiber), (fiber, content[self.fiber_node])]
        for f, ia in self.absorbed.items():
            cols = [ia]
            for node in (self.face_node[f], self.face_neighbour(f)):
                cols.append(content[node])
                if fib_of[node] >= 0:
                    cols.append(fiber[fib_of[node]])
            blocks.append((np.full(len(cols), ia), np.array(cols)))
        return blocks

    def _sparsity(self) -> sparse.csr_matrix:
        """The pattern: every entry of :meth:`jacobian_blocks`."""
        blocks = self.jacobian_blocks()
        rows = np.concatenate([r for r, _ in blocks])
        cols = np.concatenate([c for _, c in blocks])
        n = self.n_unknowns
        return sparse.csr_matrix((np.ones(len(rows), np.int8), (rows, cols)),
                                 shape=(n, n)).astype(bool).astype(np.int8)

    def held_entries(self, wet) -> tuple[list[int], list[int]]:
        """(rows, cols) of the rows θ − content(S_f)/C that replace the balance rows of
        the face nodes held in ``wet``."""
        hr, hc = [], []
        for f in wet:
            node = self.face_node[f]
            hr.append(self.content[node])
            hc.append(self.content[node])
            if self.fiber_of_node[node] >= 0:
                hr.append(self.content[node])
                hc.append(self.fiber[self.fiber_of_node[node]])
        return hr, hc

    def jacobian_structure(self, wet) -> JacobianStructure:
        """Coalesced entries for the held faces ``wet``: the entries of
        :meth:`jacobian_blocks` without the held face nodes' balance rows, and those of
        their held rows (:meth:`held_entries`)."""
        blocks = self.jacobian_blocks()
        rows = np.concatenate([r for r, _ in blocks])
        cols = np.concatenate([c for _, c in blocks])
        keep = ~np.isin(rows, self.algebraic(wet))
        hr, hc = self.held_entries(wet)
        rows = np.concatenate([rows[keep], np.array(hr, int)])
        cols = np.concatenate([cols[keep], np.array(hc, int)])
        flat, inverse = np.unique(rows * self.n_unknowns + cols, return_inverse=True)
        return JacobianStructure(flat // self.n_unknowns, flat % self.n_unknowns, keep,
                                 inverse, flat)

    def algebraic(self, wet) -> np.ndarray:
        """Indices of the algebraic unknowns (θ of the face nodes held in ``wet``)."""
        return np.array(sorted(self.content[self.face_node[f]] for f in wet), dtype=int)


def as_slice(index: np.ndarray):
    """``index`` as an equivalent slice if it is an increasing arithmetic progression,
    else ``index`` itself."""
    index = np.asarray(index)
    if index.size == 0:
        return slice(0, 0)
    step = int(index[1] - index[0]) if index.size > 1 else 1
    if step > 0 and np.array_equal(index, index[0] + step * np.arange(index.size)):
        return slice(int(index[0]), int(index[-1]) + 1, step)
    return index
