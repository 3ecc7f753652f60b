"""Keyset pagination with opaque page tokens, stable under inserts.

A token records the sort and the last row's (sort value, tie-break key); the next page starts
strictly after it, so rows inserted meanwhile never shift or repeat a page.
"""

from __future__ import annotations

import base64
import binascii
import json
from dataclasses import dataclass

from sqlalchemy import and_, func, or_
from sqlalchemy.sql import ColumnElement

from app.problems import Problem, field_error

# Nulls sort last in both directions: they are replaced by the far end of the order.
_FAR = 1e308


@dataclass(frozen=True)
class Order:
    """Sort by ``column`` (then ``tie``); numeric nullable columns get nulls last."""

    name: str
    column: ColumnElement
    tie: ColumnElement
    descending: bool = False
    nullable: bool = False

    @property
    def key(self) -> ColumnElement:
        if not self.nullable:
            return self.column
        return func.coalesce(self.column, -_FAR if self.descending else _FAR)

    def order_by(self) -> list:
        key = self.key.desc() if self.descending else self.key.asc()
        tie = self.tie.desc() if self.descending else self.tie.asc()
        return [key, tie]

    def after(self, value, tie_value) -> ColumnElement:
        if self.descending:
            return or_(self.key < value, and_(self.key == value, self.tie < tie_value))
        return or_(self.key > value, and_(self.key == value, self.tie > tie_value))

    def row_key(self, value, tie_value) -> list:
        if self.nullable and value is None:
            value = -_FAR if self.descending else _FAR
        return [value, tie_value]


def encode_token(order: Order, filters: dict, key: list) -> str:
    raw = json.dumps({"s": order.name, "f": filters, "k": key}, separators=(",", ":"))
    return base64.urlsafe_b64encode(raw.encode()).decode().rstrip("=")


def decode_token(token: str, order: Order, filters: dict) -> list:
    """The last row's key from ``token``; 400 when it is malformed or from another query."""
    try:
        padded = token + "=" * (-len(token) % 4)
        data = json.loads(base64.urlsafe_b64decode(padded.encode()))
        key = data["k"]
        same_query = data["s"] == order.name and data["f"] == filters
    except (ValueError, KeyError, TypeError, binascii.Error):
        same_query, key = False, None
    if not same_query or not isinstance(key, list) or len(key) != 2:
        raise Problem(
            400,
            "page_token is not valid for this query; repeat it with the same sort and filters",
            errors=[field_error(["query", "page_token"], "invalid page token")],
        )
    return key
