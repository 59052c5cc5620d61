"""Everything paintlabel knows about Rerun, below every stage.

- :mod:`paintlabel.rerun.log`: :class:`RerunLog`, the one module that imports ``rerun``
  (lazily: a stage not asked for ``--rrd`` never pays its import) — stages hand it plain
  arrays and bytes;
- :mod:`paintlabel.rerun.layout`: what a stage's recording shows, as plain data (views,
  panels, the opening timeline), turned into a blueprint by ``RerunLog.layout``;
- :mod:`paintlabel.rerun.cameras`: an Azure Kinect's two cameras as the viewer draws them;
- :mod:`paintlabel.rerun.viewer`: what ``paintlabel view`` asks of a stage's viewer (the
  :class:`Selection` of captures shown, the :class:`Viewer` a stage registers).

Stages import this package; it imports no stage, so ``paintlabel view`` (at the top, beside
``cli`` and ``pipeline``) can dispatch to the viewers the stages register without a cycle.
"""
