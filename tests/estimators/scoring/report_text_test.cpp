#include "estimators/scoring/report_text.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace depthsim::estimators::scoring {
namespace {

TEST(HtmlEscape, ReplacesEveryMarkupCharacter) {
    EXPECT_EQ(html_escape(R"(<a href="x">Tom & 'Jerry'</a>)"),
              "&lt;a href=&quot;x&quot;&gt;Tom &amp; &#39;Jerry&#39;&lt;/a&gt;");
    EXPECT_EQ(html_escape("&amp;"), "&amp;amp;");  // already-escaped text is escaped again
    EXPECT_EQ(html_escape("plain/path_1.pfm:depth"), "plain/path_1.pfm:depth");
    EXPECT_EQ(html_escape("d\xc3\xa9j\xc3\xa0"), "d\xc3\xa9j\xc3\xa0");  // UTF-8 passes through
    EXPECT_EQ(html_escape(""), "");
}

TEST(FormatNumber, SignificantDigitsAndSpecialValues) {
    EXPECT_EQ(format_number(0.012345), "0.01235");
    EXPECT_EQ(format_number(1234567.0), "1.235e+06");
    EXPECT_EQ(format_number(2.5, 3), "2.5");
    EXPECT_EQ(format_number(-0.0), "0");
    EXPECT_EQ(format_number(std::nan("")), "nan");
    EXPECT_EQ(format_number(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(FormatFixed, DecimalsAndNoNegativeZero) {
    EXPECT_EQ(format_fixed(-0.5, 2), "-0.50");
    EXPECT_EQ(format_fixed(-0.001, 2), "0.00");
    EXPECT_EQ(format_fixed(12.345, 0), "12");
    EXPECT_EQ(format_fixed(-0.4, 0), "0");
    EXPECT_EQ(format_fixed(3.0, 1), "3.0");
}

}  // namespace
}  // namespace depthsim::estimators::scoring
