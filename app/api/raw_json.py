"""JSON responses that embed JSON text stored in the database as it is, without decoding it.

Decoding a stored document only to encode it again is most of the cost of sending it (a full
report's payload is ~0.6 MB); the stored text was written by ``json.dumps`` and is sent on.
"""

from __future__ import annotations

import json

from fastapi.responses import Response

MEDIA_TYPE = "application/json"


def with_member(head: str, key: str, raw: str) -> str:
    """The JSON object text ``head`` with member ``key`` holding the JSON text ``raw``."""
    if not head.startswith("{") or not head.endswith("}"):
        raise ValueError(f"not the text of a JSON object: {head[:40]!r}")
    member = f"{json.dumps(key)}:{raw}"
    return f"{{{member}}}" if head == "{}" else f"{head[:-1]},{member}}}"


def json_response(text: str | bytes, status_code: int = 200) -> Response:
    """A response of JSON text (or its UTF-8 bytes) serialised beforehand (FastAPI then
    validates nothing again)."""
    return Response(text, status_code=status_code, media_type=MEDIA_TYPE)
