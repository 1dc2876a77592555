"""The exceptions of the model: each names the value at fault and what is allowed."""


class ModelError(Exception):
    """Base class of every error the model raises on purpose."""


class ParameterError(ModelError, ValueError):
    """A parameter file or value is missing, unknown, mistyped or out of range."""


class UnreachablePoseError(ModelError, ValueError):
    """A pose puts an input point out of a leg's reach."""


class JointLimitError(ModelError, ValueError):
    """A pose needs a joint angle outside its mechanical range."""


class SingularConfigurationError(ModelError, ArithmeticError):
    """A Jacobian or wrench matrix is (numerically) singular where an inverse is needed."""


class ForwardKinematicsError(ModelError, ArithmeticError):
    """Newton's method on the loop equations did not converge."""
