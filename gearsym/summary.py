"""A readable account of a model: coordinates, parameters, energies, equations, sparsity.

:func:`summarize` returns a :class:`ModelSummary` (data: ``to_dict()`` for JSON) whose
``to_text()`` is what ``gearsym inspect`` prints.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field


from gearsym.casadi_setup import ca, to_scipy
from gearsym.component import QuadraticForm
from gearsym.elements import TIME
from gearsym.lagrange import KIND_NAMES
from gearsym.model import Model

#: Expressions longer than this many characters are shortened in the text summary.
MAX_EXPRESSION = 240
#: Models up to this size get the symbolic equations and the sparsity pattern drawn.
MAX_DRAWN = 60



@dataclass
class ModelSummary:
    """What a model is, as data."""

    name: str
    coordinates: list[dict]
    parameters: list[dict]
    elements: list[dict]
    equations: list[str]
    sparsity: dict[str, dict]
    linearised: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        """The summary as plain JSON-serialisable data."""
        return asdict(self)

    def to_text(self) -> str:
        """The summary as text for a terminal."""
        lines = [f"Model {self.name}: {len(self.coordinates)} coordinates, {len(self.parameters)} parameters,"
                 f" {len(self.elements)} elements", "", "Coordinates"]
        width = max((len(c["name"]) for c in self.coordinates), default=4)
        for c in self.coordinates:
            lines.append(f"  {c['name']:<{width}}  [{c['unit']}]  {c['owner']:<12} {c['description']}")
        lines += ["", "Parameters"]
        width = max((len(p["name"]) for p in self.parameters), default=4)
        for p in self.parameters:
            state = "" if p["symbolic"] else "  (fixed)"
            source = f"  — {p['source']}" if p["source"] else ""
            lines.append(f"  {p['name']:<{width}} = {p['value']:<12.6g} [{p['unit']}]  {p['description']}{source}{state}")
        lines += ["", "Elements and their energies"]
        for e in self.elements:
            lines.append(f"  {e['name']} ({e['group']}): {e['description']}")
            for kind, text in e["energies"].items():
                lines.append(f"    {kind} = {text}")
        if self.linearised:
            lines += ["", "Linearised about q = q̇ = 0 (non-quadratic energies, at the caller's request): "
                      + ", ".join(self.linearised)]
        lines += ["", "Equations  M q̈ + C q̇ + K(t) q = F(t)"]
        lines += [f"  {eq}" for eq in self.equations]
        lines += ["", "Sparsity"]
        for name, info in self.sparsity.items():
            lines.append(f"  {name}: {info['shape'][0]}×{info['shape'][1]}, {info['nnz']} nonzeros")
            lines += [f"    {row}" for row in info.get("pattern", [])]
        return "\n".join(lines)


def _short(expression: ca.SX) -> str:
    text = str(expression)
    if len(text) <= MAX_EXPRESSION:
        return text
    return f"{text[:MAX_EXPRESSION]}… ({ca.n_nodes(expression)} nodes)"


def _energy_text(term: ca.SX | QuadraticForm) -> str:
    if isinstance(term, QuadraticForm):
        return (f"½ xᵀ A(p) x over {len(term.variables)} variables, A = Σ_j c_j(p) A_j with {len(term.parts)}"
                f" parts ({sum(m.nnz for _, m in term.parts)} stored nonzeros)")
    return _short(term)


def _pattern(matrix) -> list[str]:
    dense = matrix.toarray() != 0
    return ["".join("*" if x else "." for x in row) for row in dense]


def _equations(model: Model) -> list[str]:
    if model.size > MAX_DRAWN:
        return [f"({model.size} equations; shown symbolically for models of at most {MAX_DRAWN} coordinates)"]
    p = model.p
    # the Functions with factored parts (rank-one, affine, Kronecker) are MX: expanded to SX to be written out
    M, C, K, F = (f if f.is_a("SXFunction") else f.expand() for f in (model.M, model.C, model.K, model.F))
    M, C, K, F = M(p), C(p), K(TIME, p), F(TIME, p)
    names = model.coordinate_names
    lines = []
    for i, name in enumerate(names):
        terms = []
        for matrix, symbol in ((M, "q̈"), (C, "q̇"), (K, "q")):
            row = matrix[i, :]
            for j in range(model.size):
                entry = row[0, j]
                if not entry.is_zero():
                    terms.append(f"({_short(ca.simplify(entry))})·{symbol}[{names[j]}]")
        rhs = F[i]
        lines.append(f"{name}: " + " + ".join(terms) + f" = {_short(rhs)}")
    return lines


def summarize(model: Model) -> ModelSummary:
    """Collect the summary of ``model`` (see :class:`ModelSummary`)."""
    coordinates = [
        {"name": c.name, "unit": c.unit, "owner": c.owner, "kind": c.kind, "description": c.description}
        for c in model.coordinates
    ]
    parameters = [
        {"name": p.name, "value": p.value, "unit": p.unit, "description": p.description, "source": p.source,
         "symbolic": True}
        for p in model.parameters
    ] + [
        {"name": p.name, "value": p.value, "unit": p.unit, "description": p.description, "source": p.source,
         "symbolic": False}
        for p in model.fixed_parameters
    ]
    energies: dict[str, dict[str, list[str]]] = {}
    for term in model.stated_terms:
        energies.setdefault(term.element, {}).setdefault(KIND_NAMES[term.kind], []).append(_energy_text(term.expression))
    elements = [
        {"name": e.name, "group": e.group, "description": e.description,
         "energies": {k: " + ".join(v) for k, v in energies.get(e.name, {}).items()}}
        for e in model.element_parts
    ]
    matrices = model.static_matrices()
    sparsity = {}
    for label, matrix in (("M", matrices.M), ("K", to_scipy(model.K(0.0, model.parameter_values())))):
        info = {"shape": list(matrix.shape), "nnz": int(matrix.nnz)}
        if model.size <= MAX_DRAWN:
            info["pattern"] = _pattern(matrix)
        sparsity[label] = info
    return ModelSummary(model.name, coordinates, parameters, elements, _equations(model), sparsity,
                        list(model.linearised_elements))


__all__ = ["ModelSummary", "summarize"]
