"""BT.CPP 4 XML: the reader (text or file -> plain model) and the model it produces.

``read_text`` / ``read_file`` check the document's structure and return a
:class:`~aiobt.xml.model.Document`; turning it into a running tree is the builder's job.
"""

from __future__ import annotations

__all__ = (
    "DEFAULT_LIMITS",
    "Document",
    "NodeElement",
    "NodeModel",
    "PortModel",
    "ReaderLimits",
    "TreeDefinition",
    "read_file",
    "read_text",
)

from aiobt.xml.model import Document as Document
from aiobt.xml.model import NodeElement as NodeElement
from aiobt.xml.model import NodeModel as NodeModel
from aiobt.xml.model import PortModel as PortModel
from aiobt.xml.model import TreeDefinition as TreeDefinition
from aiobt.xml.reader import DEFAULT_LIMITS as DEFAULT_LIMITS
from aiobt.xml.reader import ReaderLimits as ReaderLimits
from aiobt.xml.reader import read_file as read_file
from aiobt.xml.reader import read_text as read_text
