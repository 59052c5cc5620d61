"""The authors' released dataset layout in and out (docs/authors_dataset.md).

:func:`import_authors` turns a folder of ``rgb_<id>.png``, ``<id>_depth.npy`` and
``<id>_labels_{red,yellow,green}.png`` into a ``labels/1`` dataset, :func:`export_dataset` a
``labels/1`` dataset into such a folder, so that a dataset made here trains in the authors'
code and theirs in paintlabel's.
"""

from paintlabel.label.authors.config import ExportDatasetConfig, ImportAuthorsConfig
from paintlabel.label.authors.exporter import ExportSummary, export_dataset
from paintlabel.label.authors.importer import ImportSummary, import_authors

__all__ = ["ExportDatasetConfig", "ExportSummary", "ImportAuthorsConfig", "ImportSummary",
           "export_dataset", "import_authors"]
