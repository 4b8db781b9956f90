"""KRL identifiers: the rule every name rmp writes into a program obeys (module, point and
subprogram names from files alike), so no free text reaches a program.

A KR C4 (KSS 8.x) name has at most 24 characters, letters, digits and ``_``, does not start
with a digit and is no KRL keyword (compared case-insensitively).
"""

from __future__ import annotations

import re

#: Longest module or variable name a KR C4 accepts.
KRL_NAME_MAX = 24

_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
#: KRL keywords a name must not equal (compared case-insensitively).
KRL_RESERVED = frozenset(
    """AND ANIN ANOUT B_AND B_EXOR B_NOT B_OR BOOL BRAKE C_DIS C_ORI C_PTP C_VEL CASE CAST_FROM
    CAST_TO CHAR CIRC CIRC_REL CONST CONTINUE DEF DEFAULT DEFDAT DEFFCT DELAY DECL DIGIN DO ELSE
    END ENDDAT ENDFCT ENDFOR ENDIF ENDLOOP ENDSWITCH ENDWHILE ENUM EXIT EXOR EXT EXTFCT FALSE FOR
    GLOBAL GOTO HALT IF IMPORT INT INTERRUPT IS LIN LIN_REL LOOP MAXIMUM MINIMUM NOT OR PRIO PTP
    PTP_REL PUBLIC REAL REPEAT RESUME RETURN SEC SIGNAL STRUC SWITCH THEN TO TRIGGER TRUE UNTIL
    WAIT WHEN WHILE""".split()
)


def is_krl_name(name: str, max_len: int = KRL_NAME_MAX) -> bool:
    """True when ``name`` is a valid KRL module/variable name of at most ``max_len`` characters."""
    return (
        isinstance(name, str)
        and 0 < len(name) <= max_len
        and bool(_IDENT.match(name))
        and name.upper() not in KRL_RESERVED
    )
