#include "adcs/status.h"

const char *adcs_status_name(int status)
{
    switch (status) {
    case ADCS_OK:
        return "ADCS_OK";
    case ADCS_ERR_ARG:
        return "ADCS_ERR_ARG";
    case ADCS_ERR_NOSPACE:
        return "ADCS_ERR_NOSPACE";
    case ADCS_ERR_LENGTH:
        return "ADCS_ERR_LENGTH";
    case ADCS_ERR_RANGE:
        return "ADCS_ERR_RANGE";
    case ADCS_ERR_ENUM:
        return "ADCS_ERR_ENUM";
    case ADCS_ERR_FLAGS:
        return "ADCS_ERR_FLAGS";
    case ADCS_ERR_NONFINITE:
        return "ADCS_ERR_NONFINITE";
    case ADCS_ERR_UNKNOWN_ID:
        return "ADCS_ERR_UNKNOWN_ID";
    case ADCS_ERR_COBS:
        return "ADCS_ERR_COBS";
    case ADCS_ERR_CRC:
        return "ADCS_ERR_CRC";
    case ADCS_ERR_VERSION:
        return "ADCS_ERR_VERSION";
    case ADCS_ERR_HASH:
        return "ADCS_ERR_HASH";
    case ADCS_ERR_TRUNCATED:
        return "ADCS_ERR_TRUNCATED";
    case ADCS_ERR_OVERSIZE:
        return "ADCS_ERR_OVERSIZE";
    case ADCS_ERR_BOOL:
        return "ADCS_ERR_BOOL";
    default:
        return "ADCS_ERR_UNKNOWN";
    }
}
