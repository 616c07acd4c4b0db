"""The client against the contract, `api/openapi.json` of this repository, read by the code
(no server): every operation has its method and every method's request is an operation;
what the client sends (path, query and body fields) is declared there; every field it reads
from an answer is a property of the schema it is read from."""

import ast
import inspect
import json
import textwrap
from pathlib import Path

from rheolab_client import client
from rheolab_client.contract import FIELDS_READ, OPERATIONS, ROW_COLUMNS

DOC = json.loads((Path(__file__).resolve().parents[3] / "api" / "openapi.json").read_text(encoding="utf-8"))
SCHEMAS = DOC["components"]["schemas"]
# The methods that make a request: (method, path of the document, ...).
REQUEST_HELPERS = {"_request", "_stream"}


def operations() -> dict[tuple[str, str], dict]:
    """Every operation of the document by (METHOD, path)."""
    return {
        (method.upper(), path): op
        for path, item in DOC["paths"].items()
        for method, op in item.items()
        if method in {"get", "post", "put", "patch", "delete"}
    }


def properties(schema: dict) -> set[str]:
    """The property names of a schema: its own, its `$ref`'s, and those of every part of an
    `allOf` (all of them hold) or a `oneOf` (any may)."""
    if "$ref" in schema:
        return properties(SCHEMAS[schema["$ref"].removeprefix("#/components/schemas/")])
    names = set(schema.get("properties", {}))
    for part in schema.get("allOf", []) + schema.get("oneOf", []):
        names |= properties(part)
    return names


def requests(tree: ast.AST) -> list[ast.Call]:
    """The calls of `_request` / `_stream` in a tree."""
    return [
        node
        for node in ast.walk(tree)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr in REQUEST_HELPERS
    ]


def made(call: ast.Call) -> tuple[str, str]:
    """The (method, path) a request call makes: both must be literals, so that this test
    reads them."""
    method, path = call.args[:2]
    assert isinstance(method, ast.Constant) and isinstance(path, ast.Constant), ast.unparse(call)
    return method.value, path.value


def literal_keys(call: ast.Call, keyword: str) -> set[str] | None:
    """The literal keys of a call's `keyword=` dict (None where it passes no dict literal:
    the client writes each request body it builds as one, so that this test reads it); a
    `**mapping` inside it adds none."""
    for k in call.keywords:
        if k.arg == keyword and isinstance(k.value, ast.Dict):
            return {key.value for key in k.value.keys if isinstance(key, ast.Constant)}
    return None


MODULE = ast.parse(inspect.getsource(client))


def test_every_operation_of_the_contract_has_a_method_and_every_method_an_operation():
    assert set(OPERATIONS) == set(operations())


def test_each_method_of_the_table_makes_its_operation():
    for operation, qualified in OPERATIONS.items():
        owner, name = qualified.split(".")
        method = getattr(getattr(client, owner), name)
        tree = ast.parse(textwrap.dedent(inspect.getsource(method)))
        assert operation in {made(c) for c in requests(tree)}, f"{qualified} does not make {operation}"


def test_the_client_sends_only_what_the_contract_declares():
    ops = operations()
    calls = requests(MODULE)
    # The helpers' own definitions call httpx, not themselves: every call found is a request.
    assert len(calls) >= len(ops)
    for call in calls:
        operation = made(call)
        assert operation in ops, f"{ast.unparse(call)}: {operation} is not in the contract"
        op = ops[operation]
        declared = {(p["in"], p["name"]) for p in op.get("parameters", [])}
        keywords = {k.arg for k in call.keywords}
        assert keywords - {"params", "json"} == {n for where, n in declared if where == "path"}, ast.unparse(call)
        query = literal_keys(call, "params")
        # A query is always one the client builds: a dict literal, so that this test reads it.
        assert query is not None or "params" not in keywords, ast.unparse(call)
        assert (query or set()) <= {n for where, n in declared if where == "query"}, ast.unparse(call)
        body = literal_keys(call, "json")
        # A body passed whole (a spec) is the caller's: only those the client builds are read.
        if body is not None:
            schema = op["requestBody"]["content"]["application/json"]["schema"]
            assert body <= properties(schema), f"{ast.unparse(call)}: {body - properties(schema)}"
    # `Lab.runs` spells its ranges `min.{path}` and `max.{path}`, as the document's patterns.
    runs = {p["name"] for p in ops[("GET", "/api/v1/runs")]["parameters"]}
    assert {"min.PATH", "max.PATH"} <= runs


def test_every_field_the_client_reads_is_in_its_schema():
    for schema, fields in [*FIELDS_READ.items(), *ROW_COLUMNS.items()]:
        assert schema in SCHEMAS, schema
        assert set(fields) <= properties(SCHEMAS[schema]), f"{schema}: {set(fields) - properties(SCHEMAS[schema])}"


def test_every_key_the_client_reads_from_an_answer_is_declared():
    declared = set().union(*FIELDS_READ.values())
    read = set()
    for node in ast.walk(MODULE):
        # answer["field"]; ROW_COLUMNS["Schema"] names a schema, not a field.
        if isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Constant) and isinstance(node.slice.value, str):
            if not (isinstance(node.value, ast.Name) and node.value.id == "ROW_COLUMNS"):
                read.add(node.slice.value)
        # answer.get("field")
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "get":
            if node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str):
                read.add(node.args[0].value)
    assert read, "the scan found no reads"
    assert read <= declared, f"read but not declared in FIELDS_READ: {read - declared}"
