"""Action schemas, plan text and symbolic plan checks.

``action_schema`` (the model), ``schema_file`` (reading a schema file, its
examples checked), ``prompting`` (the texts prompts read from a schema),
``predicates`` (the precondition language), ``vocabulary`` (object names), ``parser``
(model text -> ``Plan``), ``render`` (``Plan`` -> canonical text) and
``validator`` (preconditions and effects). Import from those modules; this
package imports nothing so that ``lera_flow.action_schemas.plan`` stays cheap.
"""
