"""Action schemas, plan text and symbolic plan checks.

``action_schema`` (the model and its YAML loader), ``predicates`` (the
precondition language), ``vocabulary`` (object names), ``parser``
(model text -> ``Plan``), ``render`` (``Plan`` -> canonical text) and
``validator`` (preconditions and effects). Import from those modules; this
package imports nothing so that ``lera_flow.schemas.plan`` stays cheap.
"""
